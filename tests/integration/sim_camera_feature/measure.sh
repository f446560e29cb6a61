#!/bin/bash
# Per-frame timing of daisy-sim, daisy-camera and daisy-feature (one camera and one feature process per
# camera) on loopback, from their debug logs: render, detect, stamp -> image published, stamp -> features.
# Usage (from the repository root):
#   tests/integration/sim_camera_feature/measure.sh OUT_DIR DURATION_S [SCENARIO] ["CAMERAS"] [DOMAIN] [BIN_DIR]
#   tests/integration/sim_camera_feature/measure.sh /tmp/m 20 deploy/scenarios/greenhouse-aisle.json "wmr1-fwd wmr1-rev" 118 build/bin
set -u
D=$1; DUR=$2; S=${3:-deploy/scenarios/greenhouse-aisle.json}; CAMS=${4:-"wmr1-fwd wmr1-rev"}; DOM=${5:-118}
B=${6:-build/bin}
rm -rf $D && mkdir -p $D
C="--loopback --domain $DOM --scenario $S --log-level debug"
for cam in $CAMS; do
  $B/daisy-feature $C --camera $cam > $D/f-$cam.log 2>&1 & echo $! > $D/f-$cam.pid
  $B/daisy-camera $C --camera $cam > $D/c-$cam.log 2>&1 & echo $! > $D/c-$cam.pid
done
sleep 4
EP=$(( $(date +%s%N) + 4000000000 ))
$B/daisy-sim $C --epoch-ns $EP --duration $DUR > $D/sim.log 2>&1; echo "sim rc=$?"
sleep 1
for f in $D/*.pid; do kill -TERM $(cat $f); done; sleep 1.5
for f in $D/*.pid; do kill -0 $(cat $f) 2>/dev/null && echo "still running $f"; done
stats() { sort -n | awk -v name="$1" '{a[NR]=$1} END{printf "%-28s n %5d  p50 %7.0f  p99 %7.0f  max %7.0f us\n", name, NR, a[int(NR*0.5+0.5)], a[int(NR*0.99+0.5)], a[NR]}'; }
grep -o "written [0-9]* us" $D/sim.log | awk '{print $2}' | stats "sim: stamp->truth written"
for cam in $CAMS; do
  echo "$cam: published $(grep -c 'stamp to publish' $D/c-$cam.log), processed $(grep -c 'stamp to features' $D/f-$cam.log)"
  grep -o "render [0-9]* us" $D/c-$cam.log | awk '{print $2}' | stats "$cam render"
  grep -o "stamp to publish [0-9]* us" $D/c-$cam.log | awk '{print $4}' | stats "$cam stamp->image"
  grep -o "detect [0-9]* us" $D/f-$cam.log | awk '{print $2}' | stats "$cam detect"
  grep -o "stamp to features [0-9]* us" $D/f-$cam.log | awk '{print $4}' | stats "$cam stamp->features"
done
