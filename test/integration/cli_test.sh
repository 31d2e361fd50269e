#!/usr/bin/env bash
# The zenith command line as a user runs it: help, version, exit codes, and a simulated
# frame detected back through the JSON Lines output.
set -u
zenith="$1"; config="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
check() {  # check EXPECTED_STATUS DESCRIPTION COMMAND...
  local want=$1 what=$2; shift 2
  "$@" >"$work/out" 2>"$work/err"; local got=$?
  if [ "$got" -ne "$want" ]; then echo "FAIL: $what: exit $got, expected $want"; cat "$work/err"; fail=1; else echo "ok: $what"; fi
}
check 0 "--version" "$zenith" --version
for c in calibrate detect localize simulate self-check "landmark ids" "landmark print" "map build" "map check" "map diff"; do
  # shellcheck disable=SC2086
  check 0 "$c --help" "$zenith" $c --help
done
check 0 "--help" "$zenith" --help
# The overview's names and summaries in two columns: two spaces at least between them.
grep '^  [a-z]' "$work/out" | grep -qv '^  [a-z-]*\( [a-z-]*\)\?  ' &&
  { echo "FAIL: a command's name runs into its summary"; cat "$work/out"; fail=1; }
check 2 "unknown command" "$zenith" frobnicate
check 2 "unknown option" "$zenith" detect --frob x.png
check 2 "missing value" "$zenith" landmark ids --count
check 2 "invalid ID" "$zenith" landmark print --id 531 --out "$work/x.svg"
check 2 "a number out of its range" "$zenith" landmark print --id 530 --dpi 10 --out "$work/x.png"
grep -q -- "--dpi: expected 72 to 4800, got 10" "$work/err" && [ ! -e "$work/x.png" ] ||
  { echo "FAIL: the range error does not name the option and its range"; cat "$work/err"; fail=1; }
check 1 "missing image" "$zenith" detect "$work/none.png"
[ "$(wc -l < "$work/err")" -eq 2 ] || { echo "FAIL: error is not one line per image plus a summary"; fail=1; }
check 1 "malformed map" "$zenith" detect --map "$config/robots/default.yaml" "$work/none.png"
grep -q "missing key 'format'" "$work/err" || { echo "FAIL: malformed map error does not name the key"; fail=1; }
check 0 "landmark ids" "$zenith" landmark ids --count 5 --min-distance 2
[ "$(wc -l < "$work/out")" -eq 5 ] || { echo "FAIL: expected 5 IDs"; fail=1; }
check 0 "landmark print pdf" "$zenith" landmark print --id 530 --out "$work/l.pdf"
head -c 8 "$work/l.pdf" | grep -q "%PDF" || { echo "FAIL: not a PDF"; fail=1; }
check 0 "simulate" "$zenith" simulate --map "$config/maps/example.yaml" --pose 0.75,0,0.2 --out "$work/f.png"
check 0 "detect --json" "$zenith" detect --json --map "$config/maps/example.yaml" "$work/f.png"
grep -q '"id": 530' "$work/out" && grep -q '"id": 1094' "$work/out" || { echo "FAIL: landmarks 530 and 1094 not detected"; cat "$work/out"; fail=1; }
# JSON Lines that a JSON reader takes, the image's name as the file system holds it (a
# quote, a backslash, a tab), and a missing image as an error object.
odd="$work/a \"quoted\" \\ name	.png"
cp "$work/f.png" "$odd"
check 1 "detect --json, odd names and a missing image" "$zenith" detect --json --map "$config/maps/example.yaml" \
  "$odd" "$work/none.png"
python3 - "$work/out" "$odd" <<'PY' || { echo "FAIL: detect --json is not JSON Lines naming the images"; cat "$work/out"; fail=1; }
import json, sys
lines = [json.loads(line) for line in open(sys.argv[1], encoding="utf-8")]
assert len(lines) == 2, lines
assert lines[0]["image"] == sys.argv[2] and len(lines[0]["landmarks"]) >= 2, lines[0]
assert lines[1]["image"].endswith("none.png") and "no such image" in lines[1]["error"], lines[1]
PY
samples=/usr/share/doc/opencv-doc/examples/data
"$zenith" landmark print --id 530 --dpi 100 --out "$work/label.png" 2>/dev/null
check 0 "calibrate OpenCV samples" "$zenith" calibrate --pattern chessboard --rows 6 --cols 9 --square-m 0.025 \
  --fix-aspect --k3 --out "$work/cal.yaml" "$samples"/left0[1-9].jpg "$samples"/left1[1-4].jpg
grep -q '"rms_px": 0.40' "$work/out" || { echo "FAIL: calibration RMS not 0.40x px"; cat "$work/out"; fail=1; }
grep -q "rms_reprojection_error_px" "$work/cal.yaml" || { echo "FAIL: calibration file lacks the RMS"; fail=1; }
check 1 "calibrate too few views" "$zenith" calibrate --pattern chessboard --rows 6 --cols 9 --square-m 0.025 \
  --out "$work/cal2.yaml" "$samples"/left01.jpg "$samples"/left02.jpg
grep -q "at least 3 usable views" "$work/err" || { echo "FAIL: too-few-views error unclear"; cat "$work/err"; fail=1; }
check 0 "calibrate skips a stray image of another size" "$zenith" calibrate --pattern chessboard --rows 6 --cols 9 \
  --square-m 0.025 --out "$work/cal4.yaml" "$work/label.png" "$samples"/left0[1-6].jpg "$samples"/left02.jpg
grep -q "label.png: pattern not found, skipped" "$work/err" || { echo "FAIL: stray image not skipped"; cat "$work/err"; fail=1; }
grep -q "left02.jpg: the board has not moved since .*left02.jpg, skipped" "$work/err" ||
  { echo "FAIL: a repeated view not skipped"; cat "$work/err"; fail=1; }
grep -q '"views_used": 6' "$work/out" || { echo "FAIL: expected the 6 views"; cat "$work/out"; fail=1; }
# A chessboard of another size: 9 x 6 inner corners, 50 px squares, on an 800 x 600 PGM.
python3 - "$work/board.pgm" <<'PY'
import sys
width, height, square, x0, y0 = 800, 600, 50, 150, 125
rows = bytearray()
for y in range(height):
    for x in range(width):
        i, j = (x - x0) // square, (y - y0) // square
        inside = 0 <= i < 10 and 0 <= j < 7
        rows.append(30 if inside and (i + j) % 2 == 0 else 225)
open(sys.argv[1], "wb").write(b"P5 %d %d 255\n" % (width, height) + bytes(rows))
PY
check 1 "calibrate views of two sizes" "$zenith" calibrate --pattern chessboard --rows 6 --cols 9 --square-m 0.025 \
  --out "$work/cal3.yaml" "$samples"/left0[1-3].jpg "$work/board.pgm"
grep -q "one camera mode" "$work/err" || { echo "FAIL: mixed-size error unclear"; cat "$work/err"; fail=1; }
[ ! -e "$work/cal2.yaml" ] && [ ! -e "$work/cal3.yaml" ] || { echo "FAIL: a failed calibration wrote a file"; fail=1; }
check 2 "calibrate bad pattern" "$zenith" calibrate --pattern stars --rows 6 --cols 9 --square-m 0.025 --out x.yaml a.png
check 0 "simulate with a robot mount" "$zenith" simulate --map "$config/maps/example.yaml" \
  --robot "$config/robots/default.yaml" --pose 0.7,0.1,0.3 --out "$work/loc.png"
check 0 "localize" "$zenith" localize --map "$config/maps/example.yaml" --calib "$config/calibration/sim_640x480.yaml" \
  --robot "$config/robots/default.yaml" "$work/loc.png"
grep -q '"landmarks_used": \[' "$work/out" || { echo "FAIL: no pose"; cat "$work/out"; fail=1; }
"$zenith" simulate --map "$config/maps/example.yaml" --pose 50,50,0 --out "$work/empty.png" >/dev/null
check 0 "localize without landmarks gives a null pose" "$zenith" localize --map "$config/maps/example.yaml" \
  --calib "$config/calibration/sim_640x480.yaml" "$work/empty.png"
grep -q '"pose": null' "$work/out" || { echo "FAIL: expected a null pose"; cat "$work/out"; fail=1; }
check 1 "localize with a calibration of another size" "$zenith" localize --map "$config/maps/example.yaml" \
  --calib "$config/calibration/sim_640x480.yaml" "$work/label.png"
grep -q "calibration is for 640x480" "$work/err" || { echo "FAIL: size mismatch not named"; cat "$work/err"; fail=1; }
four="$(dirname "$0")/../data/maps/four_landmarks.yaml"
mkdir -p "$work/seq"
check 0 "simulate a loop" "$zenith" simulate --map "$four" --robot "$config/robots/default.yaml" --trajectory loop \
  --frames 200 --out "$work/seq"
check 0 "map build" "$zenith" map build --calib "$config/calibration/sim_640x480.yaml" --robot "$config/robots/default.yaml" \
  --reference 530 --out "$work/built.yaml" "$work"/seq/frame_*.png
grep -q '"landmarks": 4' "$work/out" || { echo "FAIL: not all four landmarks mapped"; cat "$work/out"; fail=1; }
check 0 "map check" "$zenith" map check "$work/built.yaml"
check 0 "map diff" "$zenith" map diff "$four" "$work/built.yaml"
python3 - "$work/out" <<'PY' || fail=1
import json, sys
rows = [json.loads(line) for line in open(sys.argv[1])]
worst = max(r.get("distance_m", 0) for r in rows)
if len(rows) != 4 or any("only_in" in r for r in rows) or worst > 0.005:
    sys.exit(f"FAIL: map differs from the truth by {worst * 1000:.2f} mm over {len(rows)} landmarks")
print(f"ok: built map within {worst * 1000:.2f} mm of the truth")
PY
check 0 "map build --update keeps a backup" "$zenith" map build --update --calib "$config/calibration/sim_640x480.yaml" \
  --robot "$config/robots/default.yaml" --out "$work/built.yaml" "$work"/seq/frame_0000*.png
[ -s "$work/built.yaml.bak" ] || { echo "FAIL: no backup of the previous map"; fail=1; }
# Installed IDs: a list or a file; the landmarks not installed are dropped, bad IDs named.
check 0 "map build --ids LIST" "$zenith" map build --calib "$config/calibration/sim_640x480.yaml" \
  --robot "$config/robots/default.yaml" --reference 530 --ids 530,1094,2066 --out "$work/three.yaml" "$work"/seq/frame_*.png
grep -q '"landmarks": 3' "$work/out" && grep -q '"not_installed": [1-9]' "$work/out" ||
  { echo "FAIL: --ids did not restrict the map to the installed IDs"; cat "$work/out"; fail=1; }
printf '# installed\n530, 1094\n2066 18\n' > "$work/ids.txt"
check 0 "map build --ids FILE" "$zenith" map build --calib "$config/calibration/sim_640x480.yaml" \
  --robot "$config/robots/default.yaml" --reference 530 --ids "$work/ids.txt" --out "$work/four.yaml" "$work"/seq/frame_*.png
grep -q '"landmarks": 4' "$work/out" || { echo "FAIL: --ids FILE"; cat "$work/out"; fail=1; }
printf '530\n531\n' > "$work/bad_ids.txt"
check 2 "map build --ids with an invalid ID" "$zenith" map build --calib "$config/calibration/sim_640x480.yaml" \
  --robot "$config/robots/default.yaml" --ids "$work/bad_ids.txt" --out "$work/x.yaml" "$work"/seq/frame_00000.png
grep -q "bad_ids.txt:2: 531 is not a valid landmark ID" "$work/err" || { echo "FAIL: --ids error does not name file, line and ID"; cat "$work/err"; fail=1; }
# map check lists what a build would leave out: a misread one bit from a landmark, 9 mm away.
cat > "$work/phantom.yaml" <<'YAML'
format: zenith-landmark-map/1
reference_id: 530
landmarks:
  - {id: 530, x: 0.0, y: 0.0, z: 2.80, yaw: 0.0, observations: 50}
  - {id: 1094, x: 1.5, y: 0.0, z: 2.80, yaw: 0.0, observations: 40}
  - {id: 1030, x: 1.505, y: 0.008, z: 2.80, yaw: 0.0, observations: 2}
YAML
check 0 "map check with a phantom" "$zenith" map check "$work/phantom.yaml"
grep -q "landmark 1030: ambiguous, overlaps landmark 1094" "$work/out" && grep -q "landmark 1030: few_observations" "$work/out" ||
  { echo "FAIL: map check does not list the phantom"; cat "$work/out"; fail=1; }
printf 'format: zenith-landmark-map/1\nlandmarks:\n  - {id: 530, x: 0, y: 0, z: 2.8}\n' > "$work/bad.yaml"
check 1 "map check rejects a map without yaw" "$zenith" map check "$work/bad.yaml"
grep -q "bad.yaml:3: missing key 'yaw'" "$work/err" || { echo "FAIL: map error does not name line and key"; cat "$work/err"; fail=1; }
check 0 "self-check" "$zenith" self-check
exit $fail
