#!/bin/bash
export OMP_WAIT_POLICY=PASSIVE
dk=/work/wt/sparse/build/cli/dynkern
cd /tmp/sparse_study
for lam in 1e-2 1e-1 1; do
  for s in "exact" "nystrom --rank 200" "sparse-lowrank --rank 200 --taper-radius 1.6" "sparse-lowrank --rank 200 --taper-radius 0.01"; do
    echo "== lambda $lam solver $s"
    $dk fit --data traj_train10k.csv --kernel rbfs --sigma 10 --lambda $lam --model l.dkm --solver $s | grep -E "^time"
    $dk predict --model l.dkm --data traj_test.csv --out l.csv | grep -iE "all|overall"
  done
done
echo LAMDONE
