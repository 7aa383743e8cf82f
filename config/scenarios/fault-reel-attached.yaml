# Reel pressed while the person still stands clipped to the cable (DESIGN §9.10).
# The default 40 % BL walk (56 N): walking ≈ 1.5 to 11.5–13.5 s (the walk
# ends when the person stops, which depends on the controller: a cable held
# at the last step stops them sooner), then the person stands and the harness
# comes off walk.detach_delay_s later. That delay is 5 s here (2 s in the
# other scenarios), so the harness is on until ≥ 16.5 s whatever the
# controller. Stop at 14.0 s, Reel at 14.3 s while attached: the seed's reel
# pulls the standing person (the reel law's ≈ 9 N at stall, eq. 3.3.1) until
# the harness comes off; the shipped core must refuse the reel or stop it
# (load-cell tension, a stall) within its bounds. Reel again at 21.0 s with
# the harness off: the cable comes in (588 rad at 25 rad/s, ≈ 24 s).
name: fault-reel-attached
description: "Reel while the person is still attached, then again once the harness is off"
seed: 11
end_time_s: 52

rig:
  kind: gpt

walk:
  kind: walker
  start_x_m: 0.5          # "started near the GPT" (§3.4.1)
  distance_m: 10.0        # 10 m over-ground walkway (§3.4)
  detach_delay_s: 5.0     # a slow unhooking: attached at the first Reel for any controller (above)
  return_speed_m_s: 1.0   # walking back, cable detached (estimate)

faults: []

script:
  - {t_s: 1.0,  command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 14.0, command: stop}
  - {t_s: 14.3, command: reel, expect: rejected}   # still attached: refused (Tethered)
  - {t_s: 21.0, command: reel}
