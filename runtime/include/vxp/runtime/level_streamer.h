// Streaming under a GPU memory budget (`--gpu-budget`): which levels of which packages, and which pages of their
// lookup tables, are on the GPU.
//
// Two units stream: a level of a package (its points and, for the SSBVB, its lookup table with no page in it)
// and a page of a level's lookup table. Each frame the renderer asks for the level every instance wants and says
// which of that level's pages the instance's rays can reach (those in its view frustum) and which lie near the
// view (fetched ahead, after those in it); the same is asked of the level below, which stands in while pages of
// the wanted one stream. What is missing is requested, read from the mapped package and decompressed on a
// worker thread, and uploaded by a later frame within a per-frame budget of bytes sent, the most needed first.
// An instance is drawn at its level only when the level and every page of it in view are resident; until then
// the finest level below that is complete for it stands in, so streaming makes an instance coarser for a few
// frames, never holed. The coarsest level of each package is loaded whole the first time the package is seen
// and never evicted. When an upload would pass the budget, what no instance wants is evicted first (the least
// recently drawn first), then what the frame needs less than the upload (Priority: what is in view, then what
// is fetched ahead for the level standing in, then for the wanted level; nearer instances first; an instance's
// own level before the level standing in for it). Something drawn this frame may go after the frame's draws;
// its instance is drawn coarser next frame.
//
// Pages are the streamed unit of the SSBVB mode only: the points of a level are one unit (the billboards
// fetch them by the id the lookup table gives, so they are not split; at 4 bytes a point, a level's points are a
// fifth of what they were), and the points mode streams levels.
#pragma once

#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <tuple>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/gpu_point_cloud.h"

namespace vxp {

class PackageReader;
class VoxelObject;

struct StreamingStats {
  std::uint64_t budget_bytes = 0;
  std::uint64_t resident_bytes = 0;   // after this frame's uploads and evictions
  std::uint64_t requested = 0;        // levels asked for this frame that were neither resident nor on their way
  std::uint64_t uploaded = 0;         // levels uploaded at the end of this frame
  std::uint64_t evicted = 0;          // levels
  std::uint64_t pages_requested = 0;  // lookup pages, as the levels above
  std::uint64_t pages_uploaded = 0;
  std::uint64_t pages_evicted = 0;
  std::uint64_t pages_resident = 0;   // lookup pages of streamed levels on the GPU after this frame
  std::uint64_t bytes_uploaded = 0;   // sent to the GPU this frame
  std::uint64_t pending = 0;          // levels and pages being decoded or waiting for an upload
  std::uint64_t pending_in_view = 0;  // of which in an instance's view (not only fetched ahead of it)
  int instances_standing_in = 0;      // drawn coarser than they wanted, their level or a page of it not resident yet
};

class LevelStreamer {
 public:
  // Where a page lies for an instance: whether its rays can reach it (it is in the view frustum), whether it is
  // near enough the view to be fetched ahead of need (a view that moves reaches it soon), and how far it is from
  // the eye along the view (nearer pages are uploaded first).
  struct PageView {
    bool in_view = false;
    bool near_view = false;  // in_view or close to it
    double depth = 0;
  };
  // Called with a page's box in the package's normalized object space [-1,1]^3.
  using PageReach = std::function<PageView(const glm::dvec3& lo, const glm::dvec3& hi)>;

  // `lookups`: stream lookup tables too, page by page (the ssbvb mode), with `backend`. `wait_for_decodes`:
  // end_frame waits for the decodes it started, so that how many frames the view takes to complete does not
  // depend on the machine's speed (tests, reproducible benchmarks). Throws vxp::Error (usage) for a zero budget.
  LevelStreamer(std::uint64_t budget_bytes, std::uint64_t upload_bytes_per_frame, bool lookups, LookupBackend backend,
                bool wait_for_decodes = false);
  ~LevelStreamer();  // waits for the decodes in flight
  LevelStreamer(const LevelStreamer&) = delete;
  LevelStreamer& operator=(const LevelStreamer&) = delete;

  void begin_frame();
  // The level to draw `object` at this frame when it wants `wanted` (a stored level), `distance` from the eye
  // (nearer requests go first); `reach` says which pages its rays can reach (all of them when empty). Requests
  // what is missing. Throws vxp::Error (usage) when the package's coarsest level alone does not fit the budget
  // beside the other packages' coarsest levels.
  std::uint32_t level_for(VoxelObject& object, std::uint32_t wanted, double distance, const PageReach& reach = {});
  // Starts decodes and uploads what has been decoded, within the budgets; fills `stats`. Rethrows a decode's
  // error (a damaged package).
  void end_frame(StreamingStats& stats);

  std::uint64_t resident_bytes() const { return resident_bytes_; }

 private:
  using LevelKey = std::pair<VoxelObject*, std::uint32_t>;
  // A level (page == kWholeLevel: its points and its table without pages) or one page of its lookup table.
  using Unit = std::tuple<VoxelObject*, std::uint32_t, std::uint32_t>;
  static constexpr std::uint32_t kWholeLevel = 0xFFFFFFFFu;

  // How much a frame needs a level or a page, the lower the more. First the tier: in an instance's view; ahead of
  // the view for the level standing in (it covers what comes into view while the wanted level's pages stream,
  // at a quarter of their bytes); ahead of the view for the instance's own level. Then the distance of the
  // instance wanting it, then whether only to stand in for that instance's own level. A request evicts only
  // what the frame needs less (strictly), so equals never evict each other.
  struct Priority {
    int tier = 0;
    double distance = 0;
    bool stand_in = false;
    auto operator<=>(const Priority&) const = default;
    static Priority of(bool in_view, double distance, bool stand_in) {
      return {in_view ? 0 : stand_in ? 1 : 2, distance, stand_in};
    }
  };
  struct Use {                     // what eviction ranks by
    std::uint64_t last_drawn = 0;  // frame number
    std::uint64_t wanted_in = 0;   // the last frame an instance wanted it
    Priority wanted;               // the most any instance needed it in that frame
    void want(std::uint64_t frame, const Priority& priority);
  };
  struct Page : Use {
    bool resident = false;          // as planned for the end of this frame
    std::uint64_t uploaded_in = 0;  // frame number
    std::uint64_t bytes = 0;        // what it adds to its table while resident (paged: its record and blocks)
  };
  struct Level : Use {
    std::uint64_t bytes = 0;  // points and table: as planned while a frame plans, as allocated after it
    std::uint64_t points_bytes = 0;
    bool pinned = false;                       // a package's coarsest level, loaded whole
    GpuLookupTable* table = nullptr;           // owned by the object; null without lookups
    std::vector<Page> pages;                   // one per directory entry
    std::uint64_t pages_resident = 0;          // as planned
    std::uint64_t pages_bytes = 0;             // of the resident pages, as planned
    std::vector<std::uint32_t> evict, upload;  // this frame's page changes, applied at its end
    std::vector<DecodedPage> upload_pages;
  };
  struct Decoded {
    DecodedPoints points;     // a whole level
    DecodedLookup directory;  // a whole level, with lookups: its pages too when pinned
    DecodedPage page;         // a page
  };
  struct Request {
    Priority priority;           // the most any instance needs it, this frame
    double depth = 0;            // a page's distance from the eye along the view, for that instance
    std::uint64_t asked_in = 0;  // the last frame it was asked for
    bool decoding = false;
    std::unique_ptr<Decoded> ready;
  };
  struct Job {  // units of one package decoded together on a worker thread
    std::vector<Unit> units;
    std::future<std::vector<Decoded>> result;
  };

  static std::vector<Decoded> decode(const PackageReader& reader, const std::vector<Unit>& units, bool lookups);
  bool resident(const LevelKey& key) const { return levels_.count(key) != 0; }
  void load_now(const LevelKey& key);  // decode and upload a whole level, pinned, on this thread
  void upload_level(const LevelKey& key, Decoded& decoded, bool pinned);
  void request(const Unit& unit, const Priority& priority, double depth);
  struct ReachedPage {
    std::uint32_t entry;
    PageView view;
  };
  // Wants (or requests) a level and the pages of it near an instance's view, as its own level or the one
  // standing in (`own`); returns those pages.
  std::vector<ReachedPage> ask_for(VoxelObject& object, std::uint32_t level, double distance, const PageReach& reach,
                                   bool own);
  // The page directory of a level (read on first use) and its pages near the view (all of them, in view at
  // `distance`, without `reach`).
  const DecodedLookup& directory(const LevelKey& key);
  std::vector<ReachedPage> reached_pages(const LevelKey& key, double distance, const PageReach& reach);
  // Plans evictions until `bytes` more fit for something needed as much as `need`: never a pinned level or a
  // page uploaded this frame, nor, with `keep_drawn` (before the frame's draws), what the frame draws; first
  // what no instance wants this frame (least recently drawn first), then what the frame needs less than `need`
  // (the least first). A level goes only once none of its pages is resident.
  bool make_room(std::uint64_t bytes, const Priority& need, bool keep_drawn);
  void evict_level(std::map<LevelKey, Level>::iterator level);
  // Bytes a streamed level plans to hold with its resident pages taking `pages_bytes`.
  std::uint64_t planned_bytes(const LevelKey& key, const Level& level, std::uint64_t pages_bytes);
  void set_planned_bytes(const LevelKey& key, Level& level);
  // Applies the planned evictions and uploads of every level (one repack each) and counts what was allocated.
  void apply_page_changes();

  std::uint64_t budget_;
  std::uint64_t upload_per_frame_;
  bool lookups_;
  LookupBackend backend_;
  bool wait_for_decodes_;
  std::uint64_t frame_ = 0;
  std::uint64_t resident_bytes_ = 0;  // as planned; the paged back end allocates exactly that
  std::map<LevelKey, Level> levels_;
  std::map<LevelKey, DecodedLookup> directories_;
  std::map<Unit, Request> requests_;
  std::vector<Job> jobs_;
  StreamingStats frame_stats_;
};

}  // namespace vxp
