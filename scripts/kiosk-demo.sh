#!/usr/bin/env bash
# One whole simulated kiosk session, as a visitor would have it: a photo of the template sheet
# with the bundled pig on it (the file camera), capture, the child's touches (the built-in touch
# script), the real `creatureshop build`, the claim ticket, and the print sent over the
# simulated USB printer to ippeveprinter on loopback. Uses the build tree's binaries
# (cmake --preset release && cmake --build --preset release first), a private D-Bus for
# ippeveprinter (it needs one for DNS-SD) and nothing of the system's.
#
#   bash scripts/kiosk-demo.sh [WORK_DIR]      (default out/kiosk-demo)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${BUILD_DIR:-build}/bin"
for tool in creatureshop-kiosk creatureshop kiosk-demo-photo; do
  if [ ! -x "$bin/$tool" ]; then
    echo "kiosk-demo: $bin/$tool is missing: build first (cmake --preset release &&" \
      "cmake --build --preset release)" >&2
    exit 2
  fi
done
for tool in /usr/bin/dbus-daemon /usr/sbin/ippeveprinter; do
  [ -x "$tool" ] || { echo "kiosk-demo: $tool is missing: run scripts/install-deps.sh" >&2; exit 2; }
done

work="$(realpath -m "${1:-out/kiosk-demo}")"
rm -rf "$work"
mkdir -p "$work/photos" "$work/state" "$work/spool"
pids=()
cleanup() { for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

echo "kiosk-demo: photographing examples/pig on the template sheet"
"$bin/kiosk-demo-photo" examples/pig/drawing.png examples/pig/annotations.json \
  "$work/photos/still.png" "$work/annotations.json"

# A private bus: ippeveprinter registers its printer over DNS-SD and dies without a bus.
cat > "$work/bus.conf" <<CONF
<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig><type>custom</type><listen>unix:path=$work/bus.sock</listen><auth>EXTERNAL</auth>
<policy context="default"><allow send_destination="*" eavesdrop="true"/><allow receive_sender="*"/>
<allow own="*"/><allow user="*"/></policy></busconfig>
CONF
/usr/bin/dbus-daemon --config-file="$work/bus.conf" --nofork > "$work/dbus.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$work/bus.sock" ] && break; sleep 0.05; done

# A loopback port nothing listens on.
port=0
for _ in $(seq 50); do
  candidate=$((20000 + RANDOM % 40000))
  if ! (echo > "/dev/tcp/127.0.0.1/$candidate") 2>/dev/null; then port=$candidate; break; fi
done
DBUS_SYSTEM_BUS_ADDRESS="unix:path=$work/bus.sock" /usr/sbin/ippeveprinter -r off -n localhost \
  -k -p "$port" -c /bin/true -d "$work/spool" -f model/3mf -m "Test 3D" "Test 3D" \
  > "$work/ippeveprinter.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  (echo > "/dev/tcp/127.0.0.1/$port") 2>/dev/null && break
  sleep 0.05
done
echo "kiosk-demo: printer (ippeveprinter) on 127.0.0.1:$port, spooling into $work/spool"

cat > "$work/kiosk.conf" <<CONF
print.daily_cap = 0
pipeline.threads = 2
CONF
echo "kiosk-demo: one session on the simulated kiosk (the build takes about half a minute)"
"$bin/creatureshop-kiosk" --config "$work/kiosk.conf" --state-dir "$work/state" --simulate \
  --photos "$work/photos" --annotations "$work/annotations.json" \
  --printer-peer "127.0.0.1:$port" --wait-print 120 --report "$work/report.json" \
  2> "$work/kiosk.log" || { tail -20 "$work/kiosk.log" >&2; echo "kiosk-demo: the session failed; see $work/kiosk.log" >&2; exit 1; }

# A string or number field of a JSON file written by the kiosk (one field per line).
field() { sed -n "s/^ *\"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1" | head -1; }
session=$(field "$work/report.json" session)
ticket="$work/state/sessions/$session/ticket.json"
printed=$(find "$work/spool" -type f \( -name '*.dat' -o -name '*.3mf' \) | head -1)
echo "kiosk-demo: claim ticket"
echo "    claim code  $(field "$ticket" claim_code)"
echo "    job         $(field "$ticket" job_id)"
echo "    ready at    $(date -d "@$(field "$ticket" ready_at)" +%H:%M)"
echo "    label       $(field "$ticket" age_warning)"
echo "kiosk-demo: ticket    $ticket (QR code: ${ticket%.json}_qr.png)"
echo "kiosk-demo: printed   ${printed:-nothing reached the printer}"
model="$work/state/sessions/$session/build/creature.3mf"
echo "kiosk-demo: model     $model"
[ -n "$printed" ] && cmp -s "$printed" "$model" ||
  { echo "kiosk-demo: the printer did not receive the build's model byte for byte" >&2; exit 1; }
echo "kiosk-demo: the printer received the build's creature.3mf byte for byte"
