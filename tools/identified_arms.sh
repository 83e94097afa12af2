#!/usr/bin/env bash
# Regenerates the identified Panda and UR5e (config/robots/*_identified.urdf)
# and their tuned scenarios (config/experiments/*_sosm.yaml): the whole path
# of docs/identification.md on the shipped "true" arms, one command per step.
# Run from the repository root after `scripts/build release`.
set -euo pipefail
B=build/release/apps/splitloop
for arm in panda ur5e; do
  dir=results/identification/$arm
  plant=config/experiments/${arm}_true_plant.yaml
  $B excite config/robots/$arm.urdf --out $dir --base $plant
  $B run $dir/excitation.yaml --out $dir/run
  $B identify $dir/run/log.csv --robot config/robots/$arm.urdf \
    --out config/robots/${arm}_identified.urdf
  # the identified model controls the CAD arm with the true plant's errors;
  # tuned for that model off by up to 5 %, split at T_max 30 ms, the friction
  # added on the RC (its Coulomb sign, 60 ms late, would be most of the aged
  # model term: see tune's "age jump" column without it)
  $B tune $plant --set name=${arm}_sosm --set robot.urdf=config/robots/${arm}_identified.urdf \
    --set plant.urdf=config/robots/$arm.urdf --set placement=split --set network.t_max_ms=30 \
    --set controller.friction_on_rc=true --model-error-pct 5 --out config/experiments/${arm}_sosm.yaml
done
