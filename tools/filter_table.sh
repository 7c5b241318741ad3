#!/usr/bin/env bash
# Renders each fr3-like scene (its first 300 frames, 640x480) and runs semantic, geometric and doe on it;
# prints a markdown table. Interim tool until `doe run` / `doe sweep` exist. usage: tools/filter_table.sh [WORK_DIR]
set -e
cd "$(dirname "$0")/.."
out=${1:-/tmp/doe_filter_table}; mkdir -p $out
echo "| scene | variant | precision | recall | F1 | static kept | static in boxes kept | ms filter |"
echo "|---|---|---|---|---|---|---|---|"
for s in walking_static walking_xyz walking_rpy walking_halfsphere sitting_static sitting_xyz sitting_rpy sitting_halfsphere; do
  rm -rf $out/$s; build/bin/doe render scenes/$s.yaml -o $out/$s --frames 300 -q
  for v in semantic geometric doe; do
    rm -rf $out/$s.$v; build/bin/doe filter $out/$s --variant $v -o $out/$s.$v -q > /dev/null
    /usr/bin/python3 -c "
import json; m=json.load(open('$out/$s.$v/metrics.json')); f=m['filter']
print('| $s | $v | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f |' % (f['precision'], f['recall'], f['f1'], f['static_kept'], f['static_in_box_kept'], m['ms_per_frame']['filter']))"
  done
  rm -rf $out/$s
done
