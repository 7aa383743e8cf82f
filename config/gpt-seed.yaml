# gptd parameters for the seed's rig as the thesis ran it (§3.3, §3.4.1):
# config/gpt.yaml with the safety additions of DESIGN §9.7–§9.10 set to the
# seed's behaviour, for research that must reproduce Fig. 3.6 exactly (the
# §3.4.1 verification, Tables 3.2/3.3). NOT for people: with these values
# the brake is held on a person who stops with the resisted foot down, a
# stuck heel switch resists the lifted foot, Stop drops the brake in one
# tick, the first step gets the full force, a reel is not refused while
# the person is attached and a pull with the brake off is not detected
# (docs/control-core.md). Every other value is
# config/gpt.yaml's (`base:`, docs/daemon.md "Configuration files").
# Validate with:
#   gptd --check-config --config config/gpt-seed.yaml
base: gpt.yaml

brake:
  release_time_s: 0.0           # seed: Stop drops the brake at once

gait:
  check_plausibility: false     # seed: Ron = any resisted switch on (Fig. 3.6 caption)

supervisor:
  gentle_start_steps: 1         # seed: full force from the first resisted step (§3.3.4)
  single_stance_cap_s: 3600.0   # seed: no bound on the resisted stance
  double_support_min_s: 3600.0  # seed: no bound on double support ...
  double_support_cap_s: 3600.0  # ... (Fig. 3.6 has no exit from Resisting in double support)
  tether_check: false           # seed: the operator judges when to reel (§3.3.4)
  free_pull_N: 0.0              # seed: no free-phase pull check (§3.3.4)
  recoil_drop_N: 0.0            # seed: the brake holds until Roff (Fig. 3.6), whatever the cable does
