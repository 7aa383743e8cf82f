// gpt/runtime/mailbox.hpp — operator commands into the control thread.
//
// One SpscRing<OperatorCommand> per producer thread (console, DDS bridge,
// tests); the control thread polls every ring, round-robin, and takes at
// most one command per tick (Controller::step consumes one command).
// Producers are registered before the control thread starts; registration
// allocates and is not thread-safe against poll().
#pragma once

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <vector>

#include "gpt/core/types.hpp"
#include "gpt/rt/spsc_ring.hpp"

namespace gpt::runtime {

using CommandRing = rt::SpscRing<core::OperatorCommand>;

class CommandMailbox {
 public:
  static constexpr std::size_t kMaxProducers = 8;
  static constexpr std::size_t kRingCapacity = 64;

  CommandMailbox() = default;
  CommandMailbox(const CommandMailbox&) = delete;
  CommandMailbox& operator=(const CommandMailbox&) = delete;

  /// Setup time only. Returns the ring the new producer pushes into
  /// (owned by the mailbox). Throws std::length_error beyond kMaxProducers.
  CommandRing& add_producer() {
    if (rings_.size() >= kMaxProducers) throw std::length_error("CommandMailbox: too many producers");
    rings_.push_back(std::make_unique<CommandRing>(kRingCapacity));
    return *rings_.back();
  }

  /// [control thread] Take the next pending command from any producer;
  /// false when every ring is empty. Never blocks.
  bool poll(core::OperatorCommand& out) noexcept {
    const std::size_t n = rings_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = (next_ + k) % n;
      if (rings_[i]->try_pop(out)) {
        next_ = (i + 1) % n;
        return true;
      }
    }
    return false;
  }

  std::size_t producers() const noexcept { return rings_.size(); }

 private:
  std::vector<std::unique_ptr<CommandRing>> rings_;
  std::size_t next_ = 0;
};

}  // namespace gpt::runtime
