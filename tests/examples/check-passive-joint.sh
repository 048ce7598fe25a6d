#!/usr/bin/env bash
# ctest example.passive-joint: examples/passive-joint.sh runs, and its choices and numbers agree with
# hand calculations. Arguments: HS_TOOL OUT ROOT [PYTHON]
HS_TOOL=$1 OUT=$2 ROOT=$3 PYTHON=${4:-}
source "$(dirname "$0")/common.sh"
run_example passive-joint
sel=$OUT/selected.csv

# 1. Seed 000 sec. 2.2.3 by hand, l_lim = 0.3 m: at 0.5 and 0.7 m, l > l_lim, joint 3; at 0.2 m the
#    nearest proximal joint at least l_lim from the contact, joint 2 (1.2 m away).
for pair in 0.2:j2 0.5:j3 0.7:j3; do
  l=${pair%:*} want=${pair#*:}
  got=$(awk -F, -v l="$l" '$1 == l { print $2 }' "$sel")
  [ "$got" = "$want" ] || fail "distance rule at $l m: $got, expected $want"
  ok "distance rule at $l m: $got"
done

# 2. The simulated criterion at 0.5 m against closed forms (docs/validation.md, seed 000 eq. 4-5):
#    an instant release meets the person with the Kelvin-Voigt jump c v = 100 x 0.5 = 50 N at touch
#    and the force only falls after (c^2 > k mu for every free link here); the all-active arm is the
#    50 kg oscillator whose 0.06 m cover bottoms out, 814.771 N (closed_form_seed000.py).
j=$OUT/passive-select-0.5.json
for c in j1 j2 j3; do
  near "$(jq --arg c "$c" '.candidates[] | select(.passive == $c) | .peak_force_N' "$j")" 50 1e-6 "peak force, $c released at 0.5 m (c v)"
done
near "$(jq '.candidates[] | select(.passive == "none (all active)") | .peak_force_N' "$j")" 814.771 2e-3 "peak force, all active (closed form)"

# 3. Rod statics at the touch instant (the peak, the link still at rest): the free link 3 (5 kg, 1 m,
#    I = 5/3 kg m^2 about j3) passes R = F (1 - M (L/2) l / I) to its pivot, and j1 holds R x 2.5 m:
#    at 0.5 m R = F/4, 50/4 x 2.5 = 31.25 N m; at 0.7 m R = -0.05 F, 6.25 N m. Releasing j1 leaves no
#    held joint proximal to it: 0.
near "$(jq '.candidates[] | select(.passive == "j3") | .proximal_torque_Nm' "$j")" 31.25 1e-3 "held torque, j3 released at 0.5 m (rod statics)"
near "$(jq '.candidates[] | select(.passive == "j3") | .proximal_torque_Nm' "$OUT/passive-select-0.7.json")" 6.25 1e-3 "held torque, j3 released at 0.7 m (rod statics)"
near "$(jq '.candidates[] | select(.passive == "j1") | .proximal_torque_Nm' "$j")" 0 1e-9 "held torque, j1 released"
