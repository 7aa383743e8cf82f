// A loss-free virtual CAN bus joining the master and the drive emulator,
// stepped in 1 ms of virtual time.
#pragma once

#include "gpt/canopen/drive_emulator.hpp"
#include "gpt/canopen/master.hpp"

namespace gpt::canopen::test {

struct Bus {
  Master master;
  DriveEmulator drive;
  double t_s = 0.0;
  bool cut = false;          ///< the cable is unplugged: nothing passes
  bool master_quiet = false; ///< the master sends nothing (its thread stalled)
  bool drop_tpdo = false;    ///< the drive's process data is lost (heartbeats still pass)
  std::vector<CanFrame> to_master;  ///< every frame the master received

  Bus(MasterConfig mc, DriveEmulatorConfig dc) : master(mc), drive(dc) {}

  void start() {
    Outbox d;
    drive.poll(t_s, d);  // boot-up
    deliver_to_master(d);
    Outbox m;
    master.start(t_s, m);
    exchange(m, d);
  }
  void step() {
    Outbox m, d;
    drive.poll(t_s, d);
    if (!master_quiet) master.cycle(t_s, m);
    exchange(m, d);
    t_s += 0.001;
  }
  /// Steps until pred() holds or max_steps pass; true if it held.
  template <typename P>
  bool run_until(P pred, int max_steps) {
    for (int i = 0; i < max_steps; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  void exchange(Outbox& m, Outbox& d) {
    for (int round = 0; round < 64 && (!m.empty() || !d.empty()); ++round) {
      CanFrame f;
      while (m.pop(f))
        if (!cut && !master_quiet) drive.on_frame(f, t_s, d);
      deliver_to_master(d, &m);
    }
  }
  void deliver_to_master(Outbox& d, Outbox* m = nullptr) {
    Outbox sink;
    CanFrame f;
    while (d.pop(f)) {
      if (cut) continue;
      if (drop_tpdo && (f.id & 0x780) >= 0x180 && (f.id & 0x780) <= 0x480 && f.id < 0x500) continue;
      to_master.push_back(f);
      master.on_frame(f, t_s, m != nullptr ? *m : sink);
    }
  }
};

}  // namespace gpt::canopen::test
