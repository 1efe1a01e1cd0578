#include "vxp/runtime/level_streamer.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "vxp/formats/error.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {

// Decodes in flight at once: the machine's other cores are the render thread's and the driver's.
constexpr std::size_t kMaxDecoding = 2;

// What a decoded level will take on the GPU, planned before it is uploaded (the upload measures it again).
std::uint64_t planned_bytes(const DecodedPoints& points, const DecodedLookup* lookup) {
  return std::max<std::uint64_t>(points.records.size() * sizeof(PointRecord), 20) +
         (lookup ? GpuLookupTable::planned_gpu_bytes(*lookup) : 0);
}

}  // namespace

LevelStreamer::LevelStreamer(std::uint64_t budget_bytes, std::uint64_t upload_bytes_per_frame, bool lookups,
                             LookupBackend backend, bool wait_for_decodes)
    : budget_(budget_bytes),
      upload_per_frame_(upload_bytes_per_frame),
      lookups_(lookups),
      backend_(backend),
      wait_for_decodes_(wait_for_decodes) {
  if (budget_ == 0) throw Error(ErrorKind::usage, "--gpu-budget must be more than 0 MB");
  if (upload_per_frame_ == 0) throw Error(ErrorKind::usage, "--upload-budget must be more than 0 MB");
}

LevelStreamer::~LevelStreamer() {
  for (auto& [key, request] : requests_)
    if (request.decoding.valid()) request.decoding.wait();
}

void LevelStreamer::begin_frame() {
  ++frame_;
  frame_stats_ = StreamingStats{};
}

std::uint64_t LevelStreamer::upload(const Key& key, Decoded& decoded, bool pinned) {
  VoxelObject& object = *key.first;
  auto points = std::make_unique<GpuPointCloud>(decoded.points);
  std::uint64_t bytes = points->gpu_bytes();
  object.install_points(key.second, std::move(points));
  if (lookups_) {
    auto table = std::make_unique<GpuLookupTable>(decoded.lookup, backend_);
    bytes += table->gpu_bytes();
    object.install_lookup(key.second, backend_, std::move(table));
  }
  Resident& r = resident_[key];
  r.bytes = bytes;
  r.pinned = pinned;
  r.last_drawn = frame_;  // as recent as what this frame drew: not the first thing to evict
  resident_bytes_ += bytes;
  frame_stats_.bytes_uploaded += bytes;
  ++frame_stats_.uploaded;
  return bytes;
}

void LevelStreamer::load_now(const Key& key, bool pinned) {
  Decoded decoded;
  decoded.points = decode_points(key.first->reader(), key.second);
  if (lookups_) decoded.lookup = decode_lookup(key.first->reader(), key.second);
  const std::uint64_t bytes = planned_bytes(decoded.points, lookups_ ? &decoded.lookup : nullptr);
  if (!make_room(bytes, -1.0))
    throw Error(ErrorKind::usage, "--gpu-budget " + std::to_string(budget_ >> 20) +
                                      " MB: " + key.first->reader().path().string() + ": its coarsest level (" +
                                      std::to_string(key.second) + ", about " + std::to_string((bytes >> 20) + 1) +
                                      " MB) does not fit beside the other packages' coarsest levels");
  upload(key, decoded, pinned);
}

bool LevelStreamer::make_room(std::uint64_t bytes, double distance) {
  while (resident_bytes_ + bytes > budget_) {
    auto victim = resident_.end();
    auto rank = [&](const Resident& r) {  // the lowest goes first
      const bool wanted = r.wanted_in == frame_;
      return std::make_pair(wanted ? 1 : 0, wanted ? -r.wanted_distance : double(r.last_drawn));
    };
    for (auto it = resident_.begin(); it != resident_.end(); ++it) {
      const Resident& r = it->second;
      if (r.pinned || r.last_drawn == frame_ || (r.wanted_in == frame_ && r.wanted_distance <= distance)) continue;
      if (victim == resident_.end() || rank(r) < rank(victim->second)) victim = it;
    }
    if (victim == resident_.end()) return false;
    victim->first.first->evict_level(victim->first.second);
    resident_bytes_ -= victim->second.bytes;
    resident_.erase(victim);
    ++frame_stats_.evicted;
  }
  return true;
}

std::uint32_t LevelStreamer::level_for(VoxelObject& object, std::uint32_t wanted, double distance) {
  const std::uint32_t coarsest = object.levels().front();
  const Key base{&object, coarsest};
  if (!resident(base)) load_now(base, true);
  const Key key{&object, wanted};
  if (auto found = resident_.find(key); found != resident_.end()) {
    Resident& r = found->second;
    r.wanted_distance = r.wanted_in == frame_ ? std::min(r.wanted_distance, distance) : distance;
    r.wanted_in = frame_;
  } else {
    auto [it, inserted] = requests_.try_emplace(key);
    Request& r = it->second;
    r.distance = r.asked_in == frame_ ? std::min(r.distance, distance) : distance;
    r.asked_in = frame_;
    frame_stats_.requested += inserted;
  }
  // The finest resident level at or below the wanted one (the coarsest always is).
  std::uint32_t level = coarsest;
  for (std::uint32_t l : object.levels())
    if (l <= wanted && resident({&object, l})) level = l;
  resident_[{&object, level}].last_drawn = frame_;
  if (level != wanted) ++frame_stats_.instances_standing_in;
  return level;
}

void LevelStreamer::end_frame(StreamingStats& stats) {
  // A request no instance made this frame (the view moved on) is dropped unless its decode is under way.
  for (auto it = requests_.begin(); it != requests_.end();)
    it = it->second.asked_in < frame_ && !it->second.decoding.valid() ? requests_.erase(it) : std::next(it);
  // Requests nearest first: the instances that fill the most pixels get their levels first.
  std::vector<std::map<Key, Request>::iterator> order;
  for (auto it = requests_.begin(); it != requests_.end(); ++it) order.push_back(it);
  std::sort(order.begin(), order.end(), [](auto a, auto b) { return a->second.distance < b->second.distance; });

  // Start decodes for the nearest requests not yet under way, then collect the finished ones (rethrowing
  // their errors); with `wait_for_decodes` every decode started is finished here.
  std::size_t decoding = 0;
  for (auto it : order) decoding += it->second.decoding.valid();
  for (auto it : order) {
    Request& r = it->second;
    if (decoding >= kMaxDecoding) break;
    if (r.decoding.valid() || r.ready) continue;
    const PackageReader* reader = &it->first.first->reader();
    const std::uint32_t level = it->first.second;
    const bool lookups = lookups_;
    r.decoding = std::async(std::launch::async, [reader, level, lookups] {
      Decoded d;
      d.points = decode_points(*reader, level);
      if (lookups) d.lookup = decode_lookup(*reader, level);
      return d;
    });
    ++decoding;
  }
  for (auto it : order) {
    Request& r = it->second;
    if (r.decoding.valid() &&
        (wait_for_decodes_ || r.decoding.wait_for(std::chrono::seconds(0)) == std::future_status::ready))
      r.ready = std::make_unique<Decoded>(r.decoding.get());
  }

  // Upload decoded levels within the per-frame byte budget (a level larger than it goes alone) and the memory
  // budget; a level that does not fit now waits, decoded, for room.
  std::vector<Key> done;
  for (auto it : order) {
    Request& r = it->second;
    if (!r.ready) continue;
    const std::uint64_t bytes = planned_bytes(r.ready->points, lookups_ ? &r.ready->lookup : nullptr);
    if (frame_stats_.bytes_uploaded > 0 && frame_stats_.bytes_uploaded + bytes > upload_per_frame_) break;
    if (!make_room(bytes, r.distance)) continue;
    upload(it->first, *r.ready, false);
    // The plan is exact for the paged back end; the sparse one rounds to the driver's pages: evict more if
    // the real size passed the budget, or give the level back.
    if (!make_room(0, r.distance)) {
      it->first.first->evict_level(it->first.second);
      resident_bytes_ -= resident_[it->first].bytes;
      resident_.erase(it->first);
      --frame_stats_.uploaded;
      continue;
    }
    done.push_back(it->first);
  }
  for (const Key& key : done) requests_.erase(key);

  frame_stats_.budget_bytes = budget_;
  frame_stats_.resident_bytes = resident_bytes_;
  frame_stats_.pending = requests_.size();
  stats = frame_stats_;
}

}  // namespace vxp
