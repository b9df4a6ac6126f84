#!/bin/sh
# make run: the paper's two scenarios in simulation. Telemetry is recorded through
# LCM's file:// provider (no network), the summaries and CSVs are written, the
# logs are replayed through the firmware as a check, and the plots are rendered
# from the logs.  Usage: run_scenarios.sh BUILD_DIR VENV_PYTHON
set -eu
B=$1
PY=$2
OUT=$B/run
mkdir -p "$OUT"
BIN=$(dirname "$PY")
for s in pd pid; do
    echo "=== scenario $s"
    rm -f "$OUT/$s.lcm"
    "$B/rrr-sim" --scenario "$s" --csv "$OUT/$s.csv" --lcm "file://$OUT/$s.lcm?mode=w" | tee "$OUT/$s-summary.txt"
    "$B/rrr-sim" --replay "$OUT/$s.lcm" | tee -a "$OUT/$s-summary.txt"
    "$BIN/rrr-plot" "$OUT/$s.lcm" -o "$OUT/$s-plots" --title "$s scenario" > /dev/null
done
echo
echo "logs (lcm-logger format): $OUT/pd.lcm $OUT/pid.lcm"
echo "CSV:                      $OUT/pd.csv $OUT/pid.csv"
echo "summaries:                $OUT/pd-summary.txt $OUT/pid-summary.txt"
echo "plots:                    $OUT/pd-plots/ $OUT/pid-plots/ ($(ls "$OUT/pd-plots" | tr '\n' ' '))"
