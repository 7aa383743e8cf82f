// libFuzzer target: CANopen frames from a hostile bus, into the master (at
// every stage of its bring-up) and into the drive emulator. The input is a
// sequence of records: 2 bytes id (11 bits used), 1 byte flags/DLC, DLC
// data bytes; a flags bit makes a time step.
// Invariants: no crash or sanitizer report; the master never sends torque
// unless it is enabled and the drive says Operation enabled; every frame
// either side emits is a valid CAN frame; the drive's torque stays within
// 0x6072 and is zero outside Operation enabled.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "gpt/canopen/cia301.hpp"
#include "gpt/canopen/drive_emulator.hpp"
#include "gpt/canopen/master.hpp"

using namespace gpt::canopen;

namespace {
void check_out(Outbox& o) {
  CanFrame f;
  while (o.pop(f)) {
    if (!valid(f)) std::abort();
    // The decoders must accept anything without harm.
    (void)decode_sdo(f);
    (void)decode_emcy(f);
    (void)decode_heartbeat(f);
    (void)decode_nmt(f);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MasterConfig mc;
  mc.node = 1;
  Master m(mc);
  DriveEmulator d;
  Outbox mo, dout;
  double t = 0.0;
  m.start(t, mo);
  d.poll(t, dout);
  check_out(mo);
  check_out(dout);
  m.set_enable(size > 0 && (data[0] & 1) != 0);
  m.set_target_torque(500);
  std::size_t at = 0;
  while (at + 3 <= size) {
    CanFrame f;
    f.id = (static_cast<std::uint32_t>(data[at]) | (static_cast<std::uint32_t>(data[at + 1]) << 8)) & kMaxStdId;
    const std::uint8_t flags = data[at + 2];
    f.dlc = flags & 0x0F;
    f.remote = (flags & 0x10) != 0;
    at += 3;
    if (f.dlc > 8) f.dlc = 8;
    for (std::size_t i = 0; i < f.dlc && at < size; ++i) f.data[i] = data[at++];
    (void)decode_sdo(f);
    (void)decode_emcy(f);
    m.on_frame(f, t, mo);
    d.on_frame(f, t, dout);
    if ((flags & 0x20) != 0) {
      t += 0.001 * (1 + (flags >> 6));
      m.cycle(t, mo);
      d.poll(t, dout);
    }
    if (m.torque_sent() != 0 &&
        (m.phase() != Phase::kEnabled || m.drive_state() != cia402::State::kOperationEnabled))
      std::abort();
    const int max = static_cast<int>(*d.object(0x6072, 0));
    const int tq = d.torque_permille();
    if (tq > max || tq < -max) std::abort();
    if (tq != 0 && d.state() != cia402::State::kOperationEnabled) std::abort();
    check_out(mo);
    check_out(dout);
  }
  return 0;
}
