#!/bin/bash
# paired: the 3D loop with 'reassoc' (HEAD c13157b+f45ad90, worktree) and without (working tree)
PK=../shared/bench/pack3d_N10000.txt
for i in 1 2 3 4; do
  for side in with without; do
    if [ $side = with ]; then D=WORKTREE_OF_c13157b; else D=THIS_CHECKOUT; fi
    (cd $D && PYTHONPATH=$D ROCKLAB_KERNEL_DIR=KERNELS_$side python -m benchmarks.engine_throughput --packing $PK --steps 1000 --json > OUT/ab_${side}_$i.json 2>OUT/ab_${side}_$i.err)
    echo "$side $i $(python -c "import json;d=json.load(open('OUT/ab_${side}_$i.json'));print({k:v for k,v in d.items() if 'ns' in k or 'per_s' in k})")"
  done
done
