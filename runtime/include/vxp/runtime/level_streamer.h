// Streaming under a GPU memory budget (`--gpu-budget`): which levels of which packages are on the GPU.
//
// The unit streamed is one level of one package: its points and, for the SSBVB, its lookup table (the
// pages of a level are uploaded together, so a level is drawn only when all of it is there). Each frame the
// renderer asks for the level every instance wants; a level that is not resident is requested, read from the
// mapped package and decompressed on a worker thread, and uploaded by a later frame within a per-frame byte
// budget, nearest instance first. Until then the finest resident level below it stands in, so streaming
// makes an instance coarser for a few frames, never holed. The coarsest level of each package is loaded the
// first time the package is seen and never evicted. When an upload would pass the budget, levels no
// instance wants are evicted first (the least recently drawn first), then levels wanted only by instances
// farther than the one the upload is for; a level drawn in the current frame never is.
#pragma once

#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <utility>

#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/gpu_point_cloud.h"

namespace vxp {

class VoxelObject;

struct StreamingStats {
  std::uint64_t budget_bytes = 0;
  std::uint64_t resident_bytes = 0;  // after this frame's uploads and evictions
  std::uint64_t requested = 0;       // levels asked for this frame that were neither resident nor on their way
  std::uint64_t uploaded = 0;        // levels uploaded at the end of this frame
  std::uint64_t evicted = 0;
  std::uint64_t bytes_uploaded = 0;
  std::uint64_t pending = 0;      // levels being decoded or waiting for an upload
  int instances_standing_in = 0;  // drawn coarser than they wanted, their level not resident yet
};

class LevelStreamer {
 public:
  // `lookups`: stream lookup tables too (the ssbvb mode), with `backend`. `wait_for_decodes`: end_frame waits
  // for the decodes it started, so that how many frames the view takes to complete does not depend on the
  // machine's speed (tests, reproducible benchmarks). Throws vxp::Error (usage) for a zero budget.
  LevelStreamer(std::uint64_t budget_bytes, std::uint64_t upload_bytes_per_frame, bool lookups, LookupBackend backend,
                bool wait_for_decodes = false);
  ~LevelStreamer();  // waits for the decodes in flight
  LevelStreamer(const LevelStreamer&) = delete;
  LevelStreamer& operator=(const LevelStreamer&) = delete;

  void begin_frame();
  // The level to draw `object` at this frame when it wants `wanted` (a stored level), `distance` from the eye
  // (nearer requests go first). Requests `wanted` when it is missing. Throws vxp::Error (usage) when the
  // package's coarsest level alone does not fit the budget beside the other packages' coarsest levels.
  std::uint32_t level_for(VoxelObject& object, std::uint32_t wanted, double distance);
  // Starts decodes and uploads what has been decoded, within the budgets; fills `stats`. Rethrows a decode's
  // error (a damaged package).
  void end_frame(StreamingStats& stats);

  std::uint64_t resident_bytes() const { return resident_bytes_; }

 private:
  using Key = std::pair<VoxelObject*, std::uint32_t>;
  struct Decoded {
    DecodedPoints points;
    DecodedLookup lookup;
  };
  struct Resident {
    std::uint64_t bytes = 0;
    std::uint64_t last_drawn = 0;  // frame number
    std::uint64_t wanted_in = 0;   // the last frame an instance wanted exactly this level
    double wanted_distance = 0;    // the nearest such instance's distance in that frame
    bool pinned = false;           // a package's coarsest level
  };
  struct Request {
    double distance = 0;            // the nearest instance asking for it, this frame
    std::uint64_t asked_in = 0;     // the last frame it was asked for
    std::future<Decoded> decoding;  // invalid until started
    std::unique_ptr<Decoded> ready;
  };

  bool resident(const Key& key) const { return resident_.count(key) != 0; }
  void load_now(const Key& key, bool pinned);  // decode and upload on this thread
  std::uint64_t upload(const Key& key, Decoded& decoded, bool pinned);
  // Evicts levels until `bytes` more fit: never a pinned level or one drawn this frame, first those no instance
  // wants this frame (least recently drawn first), then those wanted only by instances farther than `distance`.
  bool make_room(std::uint64_t bytes, double distance);

  std::uint64_t budget_;
  std::uint64_t upload_per_frame_;
  bool lookups_;
  LookupBackend backend_;
  bool wait_for_decodes_;
  std::uint64_t frame_ = 0;
  std::uint64_t resident_bytes_ = 0;
  std::map<Key, Resident> resident_;
  std::map<Key, Request> requests_;
  StreamingStats frame_stats_;
};

}  // namespace vxp
