#!/bin/bash
# Item 6 measurement: the client's loop against the kinematic virtual COBOTTA on a loaded host.
set -u
cd /work/wt/cell
BIN=/work/wt/cell/target/release/ffpick
P=/tmp/cellw/p.toml
OUT=/tmp/cellw/runs/loop20
rm -rf $OUT
busy=()
for i in 1 2; do (while :; do :; done) & busy+=($!); done
$BIN sim-cobotta --profile $P --listen 127.0.0.1:5917 --backing kinematic --realtime > /tmp/cellw/runs/loop-sc.out 2>&1 &
SC=$!
sleep 1.5
trips=0
$BIN campaign --profile $P --trials 20 --no-estimation --set campaign.max_attempts=2 --out $OUT > /tmp/cellw/runs/loop-c0.out 2> /tmp/cellw/runs/loop-c0.err
rc=$?
while [ $rc -eq 1 ] && [ $trips -lt 40 ]; do
  trips=$((trips+1))
  grep "campaign ended" /tmp/cellw/runs/loop-c$((trips-1)).err >> /tmp/cellw/runs/loop-trips.txt
  $BIN campaign --resume $OUT > /tmp/cellw/runs/loop-c$trips.out 2> /tmp/cellw/runs/loop-c$trips.err
  rc=$?
done
echo "trips=$trips rc=$rc" > /tmp/cellw/runs/loop-result.txt
for p in "${busy[@]}"; do kill $p; done
kill -INT $SC; wait $SC
