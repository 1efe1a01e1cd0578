// Work items computed in parallel and consumed in order: the shape of every streaming stage (tiles voxelized
// on all cores, their voxels appended to the package's levels in Morton order). A thin wrapper over
// tbb::parallel_pipeline: item i is made by `produce(i)` on any thread, at most `in_flight` items exist at
// once (the memory bound), and `consume(i, result)` sees the items one at a time in increasing i. The result
// therefore depends only on produce and consume, never on the thread count. Polls the interrupt flag between
// items (tools/common/interrupt.h) and throws Interrupted after the items in flight are done.
#pragma once

#include <tbb/parallel_pipeline.h>

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "tools/common/interrupt.h"

namespace vxp {

template <class Result, class Produce, class Consume>
void ordered_pipeline(std::size_t count, std::size_t in_flight, Produce&& produce, Consume&& consume) {
  struct Item {
    std::size_t index;
    Result result;
  };
  if (in_flight < 1) in_flight = 1;
  // The items in flight are always a run of fewer than `in_flight` consecutive indices (made and consumed in
  // order, one token each), so slot i % in_flight is free when item i is made. The slots own the items: an
  // exception in any filter frees what was made and not yet consumed.
  std::vector<std::unique_ptr<Item>> slots(in_flight);
  std::size_t next = 0;
  bool interrupted = false;
  tbb::parallel_pipeline(
      in_flight,
      tbb::make_filter<void, Item*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& control) -> Item* {
        if (next == count || (interrupted = interrupt_requested())) {
          control.stop();
          return nullptr;
        }
        auto& slot = slots[next % in_flight];
        slot = std::make_unique<Item>(Item{next++, Result{}});
        return slot.get();
      }) & tbb::make_filter<Item*, Item*>(tbb::filter_mode::parallel, [&](Item* item) {
        item->result = produce(item->index);
        return item;
      }) & tbb::make_filter<Item*, void>(tbb::filter_mode::serial_in_order, [&](Item* item) {
        const std::size_t index = item->index;
        consume(index, std::move(item->result));
        slots[index % in_flight].reset();
      }));
  if (interrupted) throw Interrupted();
}

}  // namespace vxp
