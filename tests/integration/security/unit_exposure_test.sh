#!/usr/bin/env bash
# unit_exposure_test.sh UNIT MAX — the shipped unit's systemd-analyze
# exposure score is at most MAX, and it still grants what real time and the
# devices need. Exit 77 (skipped) without systemd-analyze.
set -euo pipefail
unit=$1
max=$2
if ! command -v systemd-analyze >/dev/null; then
  echo "SKIP: systemd-analyze not installed (Debian package systemd)"
  exit 77
fi
out=$(systemd-analyze security --offline=yes "$unit" 2>&1) || true
score=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p' <<<"$out")
if [[ -z "$score" ]]; then
  echo "FAIL: no exposure score in the output of systemd-analyze security --offline=yes $unit:"
  echo "$out"
  exit 1
fi
echo "exposure of $(basename "$unit"): $score (bound $max)"
fail=0
if ! awk -v s="$score" -v m="$max" 'BEGIN { exit !(s <= m) }'; then
  echo "FAIL: exposure $score > $max"
  echo "$out" | grep '✗' || true
  fail=1
fi
# What the daemon needs must survive the hardening.
for want in 'LimitRTPRIO=' 'LimitMEMLOCK=infinity' 'CAP_SYS_NICE' 'CAP_IPC_LOCK' 'DeviceAllow=char-ttyUSB rw' \
  'DeviceAllow=char-ttyACM rw' 'DeviceAllow=char-comedi rw' 'RestrictRealtime=no' 'Type=notify' 'WatchdogSec=' \
  'IPAddressAllow=localhost' '--dds-security'; do
  if ! grep -q -- "$want" "$unit"; then
    echo "FAIL: $unit lacks $want"
    fail=1
  fi
done
if grep -q -- '^Environment=.*--dds-insecure' "$unit"; then
  echo "FAIL: the shipped unit turns DDS Security off"
  fail=1
fi
# Parse warnings go to stderr with exit 0 (NOTES "systemd 252"): none allowed
# other than the missing binary of an uninstalled tree.
warn=$(systemd-analyze verify "$unit" 2>&1 | grep -v 'is not executable: No such file or directory' || true)
if [[ -n "$warn" ]]; then
  echo "FAIL: systemd-analyze verify: $warn"
  fail=1
fi
exit $fail
