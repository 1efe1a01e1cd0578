#include "vxp/runtime/level_streamer.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {

// Jobs decoding at once: the machine's other cores are the render thread's and the driver's.
constexpr std::size_t kMaxDecoding = 2;
// Units one job decodes: a page is small (a few KiB of occupancy code), so they go in batches.
constexpr std::size_t kUnitsPerJob = 512;

// What a decoded level's points will take on the GPU, planned before they are uploaded.
std::uint64_t planned_points_bytes(const DecodedPoints& points) { return GpuPointCloud::planned_gpu_bytes(points); }

}  // namespace

void LevelStreamer::Use::want(std::uint64_t frame, const Priority& priority) {
  if (wanted_in != frame || priority < wanted) wanted = priority;
  wanted_in = frame;
}

LevelStreamer::LevelStreamer(std::uint64_t budget_bytes, std::uint64_t upload_bytes_per_frame, bool lookups,
                             LookupBackend backend, bool wait_for_decodes)
    : budget_(budget_bytes),
      upload_per_frame_(upload_bytes_per_frame),
      lookups_(lookups),
      backend_(backend),
      wait_for_decodes_(wait_for_decodes) {
  if (budget_ == 0) throw Error(ErrorKind::usage, "the GPU budget must be more than 0 bytes");
  if (upload_per_frame_ == 0) throw Error(ErrorKind::usage, "the upload budget must be more than 0 bytes a frame");
}

LevelStreamer::~LevelStreamer() {
  for (Job& job : jobs_)
    if (job.result.valid()) job.result.wait();
}

void LevelStreamer::begin_frame() {
  ++frame_;
  frame_stats_ = StreamingStats{};
}

std::vector<LevelStreamer::Decoded> LevelStreamer::decode(const PackageReader& reader, const std::vector<Unit>& units,
                                                          bool lookups) {
  std::map<std::uint32_t, LookupPages> directories;  // each level's read once per job
  std::vector<Decoded> decoded(units.size());
  for (std::size_t i = 0; i < units.size(); ++i) {
    const auto [object, level, page] = units[i];
    if (page == kWholeLevel) {
      decoded[i].points = decode_points(reader, level, !lookups);  // the points mode draws points by their cells
      if (lookups) decoded[i].directory = decode_lookup_directory(reader, level);
      continue;
    }
    auto it = directories.find(level);
    if (it == directories.end())
      it = directories
               .emplace(std::piecewise_construct, std::forward_as_tuple(level), std::forward_as_tuple(reader, level))
               .first;
    const PageEntry& entry = it->second.entries().at(page);
    decoded[i].page = decode_page(it->second.header(), entry, it->second.read_page_codes(entry));
  }
  return decoded;
}

const DecodedLookup& LevelStreamer::directory(const LevelKey& key) {
  auto it = directories_.find(key);
  if (it == directories_.end())
    it = directories_.emplace(key, decode_lookup_directory(key.first->reader(), key.second)).first;
  return it->second;
}

std::vector<LevelStreamer::ReachedPage> LevelStreamer::reached_pages(const LevelKey& key, double distance,
                                                                     const PageReach& reach) {
  const DecodedLookup& d = directory(key);
  const double grid = d.header.grid_cells;
  std::vector<ReachedPage> pages;
  for (std::uint32_t e = 0; e < d.entries.size(); ++e) {
    // The page's cells and one more around them: a ray at the page's edge must not miss it by rounding.
    glm::dvec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      const double size = d.header.page_size[a], first = double(d.entries[e].page[a]) * size;
      lo[a] = -1 + 2 * (first - 1) / grid;
      hi[a] = -1 + 2 * (first + size + 1) / grid;
    }
    const PageView view = reach ? reach(lo, hi) : PageView{true, true, distance};
    if (view.near_view || view.in_view) pages.push_back({e, view});
  }
  return pages;
}

std::uint64_t LevelStreamer::planned_bytes(const LevelKey& key, const Level& level, std::uint64_t pages_bytes) {
  return level.points_bytes + (lookups_ ? GpuLookupTable::base_gpu_bytes(directory(key)) + pages_bytes : 0);
}

void LevelStreamer::set_planned_bytes(const LevelKey& key, Level& level) {
  const std::uint64_t bytes = planned_bytes(key, level, level.pages_bytes);
  resident_bytes_ = resident_bytes_ - level.bytes + bytes;
  level.bytes = bytes;
}

void LevelStreamer::upload_level(const LevelKey& key, Decoded& decoded, bool pinned) {
  VoxelObject& object = *key.first;
  Level& level = levels_[key];
  auto points = std::make_unique<GpuPointCloud>(decoded.points);
  level.points_bytes = points->gpu_bytes();
  object.install_points(key.second, std::move(points));
  level.bytes = level.points_bytes;
  if (lookups_) {
    auto table = pinned ? std::make_unique<GpuLookupTable>(decoded.directory, backend_)
                        : GpuLookupTable::without_pages(decoded.directory, backend_);
    level.table = table.get();
    level.pages.assign(decoded.directory.entries.size(), Page{});
    if (pinned) {
      for (std::size_t e = 0; e < level.pages.size(); ++e) {
        level.pages[e].resident = true;
        level.pages[e].bytes = GpuLookupTable::page_gpu_bytes(decoded.directory, decoded.directory.pages[e]);
        level.pages_bytes += level.pages[e].bytes;
      }
      level.pages_resident = level.pages.size();
    }
    level.bytes += table->gpu_bytes();
    object.install_lookup(key.second, backend_, std::move(table));
  }
  level.pinned = pinned;
  level.last_drawn = frame_;  // as recent as what this frame drew: not the first thing to evict
  resident_bytes_ += level.bytes;
  frame_stats_.bytes_uploaded += level.bytes;
  ++frame_stats_.uploaded;
}

void LevelStreamer::load_now(const LevelKey& key) {
  Decoded decoded;
  decoded.points = decode_points(key.first->reader(), key.second, !lookups_);
  std::uint64_t bytes = planned_points_bytes(decoded.points);
  if (lookups_) {
    decoded.directory = decode_lookup(key.first->reader(), key.second);
    bytes += GpuLookupTable::base_gpu_bytes(decoded.directory);
    for (const DecodedPage& page : decoded.directory.pages)
      bytes += GpuLookupTable::page_gpu_bytes(decoded.directory, page);
  }
  if (!make_room(bytes, Priority{0, -1.0, false}, true))  // before all that any instance wants
    throw Error(ErrorKind::usage, "a GPU budget of " + std::to_string(budget_ >> 20) +
                                      " MB: " + key.first->reader().path().string() + ": its coarsest level (" +
                                      std::to_string(key.second) + ", about " + std::to_string((bytes >> 20) + 1) +
                                      " MB) does not fit beside the other packages' coarsest levels");
  apply_page_changes();
  upload_level(key, decoded, true);
}

void LevelStreamer::request(const Unit& unit, const Priority& priority, double depth) {
  auto [it, inserted] = requests_.try_emplace(unit);
  Request& r = it->second;
  if (r.asked_in != frame_ || std::make_pair(priority, depth) < std::make_pair(r.priority, r.depth)) {
    r.priority = priority;
    r.depth = depth;
  }
  r.asked_in = frame_;
  (std::get<2>(unit) == kWholeLevel ? frame_stats_.requested : frame_stats_.pages_requested) += inserted;
}

void LevelStreamer::evict_level(std::map<LevelKey, Level>::iterator level) {
  level->first.first->evict_level(level->first.second);
  resident_bytes_ -= level->second.bytes;
  levels_.erase(level);
  ++frame_stats_.evicted;
}

bool LevelStreamer::make_room(std::uint64_t bytes, const Priority& need, bool keep_drawn) {
  auto evictable = [&](const Use& u) {
    return !(keep_drawn && u.last_drawn == frame_) && !(u.wanted_in == frame_ && u.wanted <= need);
  };
  auto before = [&](const Use& a, const Use& b) {  // whether `a` goes before `b`
    const bool a_wanted = a.wanted_in == frame_, b_wanted = b.wanted_in == frame_;
    if (a_wanted != b_wanted) return !a_wanted;
    return a_wanted ? b.wanted < a.wanted : a.last_drawn < b.last_drawn;
  };
  while (resident_bytes_ + bytes > budget_) {
    auto victim_level = levels_.end();
    std::uint32_t victim_page = kWholeLevel;
    const Use* victim = nullptr;
    for (auto it = levels_.begin(); it != levels_.end(); ++it) {
      Level& level = it->second;
      if (level.pinned) continue;
      if (level.pages_resident == 0) {
        if (evictable(level) && (!victim || before(level, *victim)))
          victim_level = it, victim_page = kWholeLevel, victim = &level;
        continue;
      }
      for (std::uint32_t e = 0; e < level.pages.size(); ++e) {
        const Page& page = level.pages[e];
        if (page.resident && page.uploaded_in != frame_ && evictable(page) && (!victim || before(page, *victim)))
          victim_level = it, victim_page = e, victim = &page;
      }
    }
    if (!victim) return false;
    if (victim_page == kWholeLevel) {
      evict_level(victim_level);
      continue;
    }
    Level& level = victim_level->second;
    level.pages[victim_page].resident = false;
    --level.pages_resident;
    level.pages_bytes -= level.pages[victim_page].bytes;
    level.evict.push_back(victim_page);
    set_planned_bytes(victim_level->first, level);
    ++frame_stats_.pages_evicted;
  }
  return true;
}

void LevelStreamer::apply_page_changes() {
  for (auto& [key, level] : levels_) {
    if (level.evict.empty() && level.upload.empty()) continue;
    level.table->update_pages(level.evict, level.upload, level.upload_pages);
    level.evict.clear();
    level.upload.clear();
    level.upload_pages.clear();
    level.upload_pages.shrink_to_fit();
    // The paged back end allocates what was planned; the sparse one rounds to the driver's pages.
    const std::uint64_t bytes = level.points_bytes + level.table->gpu_bytes();
    resident_bytes_ = resident_bytes_ - level.bytes + bytes;
    level.bytes = bytes;
  }
}

std::vector<LevelStreamer::ReachedPage> LevelStreamer::ask_for(VoxelObject& object, std::uint32_t level,
                                                               double distance, const PageReach& reach, bool own) {
  const LevelKey key{&object, level};
  const auto found = levels_.find(key);
  if (found != levels_.end())
    found->second.want(frame_, Priority::of(true, distance, !own));
  else
    request({&object, level, kWholeLevel}, Priority::of(true, distance, !own), 0);
  if (!lookups_ || (found != levels_.end() && found->second.pinned)) return {};
  auto pages = reached_pages(key, distance, reach);
  for (const ReachedPage& page : pages)
    if (found != levels_.end() && found->second.pages[page.entry].resident)
      found->second.pages[page.entry].want(frame_, Priority::of(page.view.in_view, distance, !own));
    else
      request({&object, level, page.entry}, Priority::of(page.view.in_view, distance, !own), page.view.depth);
  return pages;
}

std::uint32_t LevelStreamer::level_for(VoxelObject& object, std::uint32_t wanted, double distance,
                                       const PageReach& reach) {
  const auto& levels = object.levels();
  const std::uint32_t coarsest = levels.front();
  if (!resident({&object, coarsest})) load_now({&object, coarsest});

  // Ask for the wanted level and its pages near the instance's view, and for the same of the level below it:
  // that one stands in while pages of the wanted level are missing (a view that moves keeps asking for new
  // pages), and with about a quarter as many pages it is complete sooner.
  const auto wanted_at = std::lower_bound(levels.begin(), levels.end(), wanted);
  const std::uint32_t below = wanted_at == levels.begin() ? wanted : *(wanted_at - 1);
  const auto wanted_pages = ask_for(object, wanted, distance, reach, true);
  const auto below_pages = below != wanted ? ask_for(object, below, distance, reach, false) : wanted_pages;

  // Draw the finest level at or below the wanted one whose pages in view are all resident (the coarsest's are).
  for (auto l = levels.rbegin(); l != levels.rend(); ++l) {
    if (*l > wanted) continue;
    const auto it = levels_.find({&object, *l});
    if (it == levels_.end()) continue;
    Level& level = it->second;
    std::vector<ReachedPage> pages;
    if (lookups_ && !level.pinned)
      pages = *l == wanted ? wanted_pages : *l == below ? below_pages : reached_pages(it->first, distance, reach);
    if (!std::all_of(pages.begin(), pages.end(),
                     [&](const ReachedPage& p) { return !p.view.in_view || level.pages[p.entry].resident; }))
      continue;
    // What is drawn is wanted as much as what the instance asked for, as its own level or standing in.
    level.last_drawn = frame_;
    level.want(frame_, Priority::of(true, distance, *l != wanted));
    for (const ReachedPage& p : pages)
      if (p.view.in_view) {
        level.pages[p.entry].last_drawn = frame_;
        level.pages[p.entry].want(frame_, Priority::of(true, distance, *l != wanted));
      }
    if (*l != wanted) ++frame_stats_.instances_standing_in;
    return *l;
  }
  return coarsest;  // not reached: the coarsest level is resident and complete
}

void LevelStreamer::end_frame(StreamingStats& stats) {
  // A request no instance made this frame (the view moved on) is dropped unless its decode is under way.
  for (auto it = requests_.begin(); it != requests_.end();)
    it = it->second.asked_in < frame_ && !it->second.decoding ? requests_.erase(it) : std::next(it);
  // Requests in the order of their need (Priority), except that of one instance and one need the coarser level
  // goes first: it stands in for the finer one and, with fewer pages, is complete sooner. Then nearer pages.
  std::vector<std::map<Unit, Request>::iterator> order;
  for (auto it = requests_.begin(); it != requests_.end(); ++it) order.push_back(it);
  std::sort(order.begin(), order.end(), [](auto a, auto b) {
    const Priority &pa = a->second.priority, &pb = b->second.priority;
    return std::make_tuple(pa.tier, pa.distance, std::get<1>(a->first), a->second.depth) <
           std::make_tuple(pb.tier, pb.distance, std::get<1>(b->first), b->second.depth);
  });

  // Start jobs for the most needed requests not yet under way: a level alone (its points take longest), or pages
  // of one package. Then collect the finished jobs (rethrowing their errors); with `wait_for_decodes` every job
  // started is finished here.
  for (auto it = order.begin(); it != order.end() && jobs_.size() < kMaxDecoding; ++it) {
    if ((*it)->second.decoding || (*it)->second.ready) continue;
    VoxelObject* object = std::get<0>((*it)->first);
    const bool whole_level = std::get<2>((*it)->first) == kWholeLevel;
    Job job;
    for (auto same = it; same != order.end() && job.units.size() < (whole_level ? 1 : kUnitsPerJob); ++same) {
      Request& r = (*same)->second;
      if (std::get<0>((*same)->first) != object || (std::get<2>((*same)->first) == kWholeLevel) != whole_level ||
          r.decoding || r.ready)
        continue;
      r.decoding = true;
      job.units.push_back((*same)->first);
    }
    const PackageReader* reader = &object->reader();
    job.result = std::async(std::launch::async, [reader, units = job.units, lookups = lookups_] {
      return decode(*reader, units, lookups);
    });
    jobs_.push_back(std::move(job));
  }
  for (auto job = jobs_.begin(); job != jobs_.end();) {
    if (!wait_for_decodes_ && job->result.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      ++job;
      continue;
    }
    std::vector<Decoded> decoded = job->result.get();
    for (std::size_t i = 0; i < job->units.size(); ++i) {
      Request& r = requests_.at(job->units[i]);  // a request decoding is never dropped
      r.decoding = false;
      r.ready = std::make_unique<Decoded>(std::move(decoded[i]));
    }
    job = jobs_.erase(job);
  }

  // Plan the uploads of what has been decoded, in the order of need, within the per-frame budget of bytes sent
  // (a unit larger than it goes alone) and the memory budget; what does not fit now waits, decoded, for room. A
  // page waits for its level. Levels are uploaded at once, pages in one batch per level at the end.
  std::vector<Unit> done;
  std::vector<std::pair<LevelKey, std::uint32_t>> fresh_pages;
  for (auto it : order) {
    Request& r = it->second;
    if (!r.ready) continue;
    const auto [object, l, e] = it->first;
    const LevelKey key{object, l};
    auto level = levels_.find(key);
    if (e == kWholeLevel) {
      if (level != levels_.end()) {  // loaded whole meanwhile (a coarsest level)
        done.push_back(it->first);
        continue;
      }
      const std::uint64_t bytes =
          planned_points_bytes(r.ready->points) + (lookups_ ? GpuLookupTable::base_gpu_bytes(r.ready->directory) : 0);
      if (frame_stats_.bytes_uploaded > 0 && frame_stats_.bytes_uploaded + bytes > upload_per_frame_) break;
      if (!make_room(bytes, r.priority, false)) continue;
      upload_level(key, *r.ready, false);
      done.push_back(it->first);
      continue;
    }
    if (level == levels_.end()) continue;
    if (level->second.pages[e].resident) {
      done.push_back(it->first);
      continue;
    }
    // A page sends its record and blocks, and adds as much to the memory held (the paged pool is sized to what is
    // resident). Making room may take pages of this level or, when none is resident, the level.
    const std::uint64_t sent = GpuLookupTable::page_gpu_bytes(directory(key), r.ready->page);
    if (frame_stats_.bytes_uploaded > 0 && frame_stats_.bytes_uploaded + sent > upload_per_frame_) break;
    bool fits = false;
    while (level != levels_.end()) {
      const std::uint64_t bytes =
          planned_bytes(key, level->second, level->second.pages_bytes + sent) - level->second.bytes;
      if (resident_bytes_ + bytes <= budget_) {
        fits = true;
        break;
      }
      if (!make_room(bytes, r.priority, false)) break;
      level = levels_.find(key);
    }
    if (!fits) continue;
    Level& target = level->second;
    Page& page = target.pages[e];
    page.resident = true;
    page.uploaded_in = frame_;
    page.bytes = sent;
    ++target.pages_resident;
    target.pages_bytes += sent;
    target.upload.push_back(e);
    target.upload_pages.push_back(std::move(r.ready->page));
    set_planned_bytes(key, target);
    frame_stats_.bytes_uploaded += sent;
    ++frame_stats_.pages_uploaded;
    fresh_pages.emplace_back(key, e);
    done.push_back(it->first);
  }
  for (const Unit& unit : done) requests_.erase(unit);
  apply_page_changes();
  // The plan is exact for the paged back end; the sparse one rounds to the driver's pages: give back this
  // frame's newest pages while the allocation passes the budget.
  while (resident_bytes_ > budget_ && !fresh_pages.empty()) {
    const auto [key, e] = fresh_pages.back();
    fresh_pages.pop_back();
    Level& level = levels_.at(key);
    level.pages[e].resident = false;
    --level.pages_resident;
    level.pages_bytes -= level.pages[e].bytes;
    level.evict.push_back(e);
    --frame_stats_.pages_uploaded;
    apply_page_changes();
  }

  frame_stats_.budget_bytes = budget_;
  frame_stats_.resident_bytes = resident_bytes_;
  for (const auto& [key, level] : levels_) frame_stats_.pages_resident += level.pages_resident;
  frame_stats_.pending = requests_.size();
  for (const auto& [unit, r] : requests_) frame_stats_.pending_in_view += r.priority.tier == 0;
  stats = frame_stats_;
}

}  // namespace vxp
