#!/usr/bin/env bash
# The .deb as a user gets it: cpack builds it, dpkg-deb unpacks it into a temporary root, and the
# unpacked semvtr, run from an unrelated folder with an empty home, detects the objects of a photo
# and serves the console and the REST API on 127.0.0.1. Exit 77: skipped (no models/).
# usage: install_test.sh CPACK BUILD_DIR SOURCE_DIR COMPILED_IN_DATA_DIR
set -euo pipefail
cpack=$1 build=$2 source=$3 compiled_in=$4
if [[ ! -f $source/models/ssd_mobilenet_v2_coco_lean.onnx ]]; then
  echo "skipped: models/ is absent; run \`bash scripts/setup-models.sh\`"
  exit 77
fi
tmp=$(mktemp -d /tmp/semvtr-install-test.XXXXXX)
server=
cleanup() {
  if [[ -n $server ]]; then kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAILED: $*" >&2; exit 1; }

"$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack"; }
deb=$(echo "$tmp"/pkg/semvtr_*.deb)
[[ -f $deb ]] || fail "no semvtr_*.deb in $tmp/pkg"
depends=$(dpkg-deb -f "$deb" Depends)
echo "$(basename "$deb"): $(stat -c %s "$deb") bytes; Depends: $depends"
for package in libopencv-dnn libavcodec libc6; do
  [[ $depends == *$package* ]] || fail "Depends lacks $package"
done
dpkg-deb -x "$deb" "$tmp/root"
semvtr=$tmp/root/usr/bin/semvtr

# Nothing but the unpacked tree to find files in.
mkdir -p "$tmp/elsewhere" "$tmp/home"
cd "$tmp/elsewhere"
export HOME=$tmp/home
unset XDG_DATA_HOME SEMVTR_DATA_DIR SEMVTR_WEB_DIR

detected=$("$semvtr" detect --json /usr/share/darknet/data/dog.jpg) || fail "semvtr detect"
for object in dog bicycle; do
  grep -q "\"class\":\"$object\"" <<<"$detected" || fail "detect did not find the $object: $detected"
done

"$semvtr" serve --port 0 --data "$tmp/data" >"$tmp/serve.log" 2>&1 &
server=$!
for _ in $(seq 300); do
  grep -q "operator: " "$tmp/serve.log" && break
  kill -0 "$server" 2>/dev/null || { cat "$tmp/serve.log"; fail "semvtr serve exited"; }
  sleep 0.1
done
url=$(sed -n 's/.*operator: \(http[^ ]*\).*/\1/p' "$tmp/serve.log")
[[ -n $url ]] || { cat "$tmp/serve.log"; fail "semvtr serve printed no URL"; }
base=${url%%/?token=*} token=${url##*token=}
[[ $base == http://127.0.0.1:* ]] || fail "not on loopback: $base"
# Into a file first: `curl | grep -q` fails under pipefail whenever grep exits before curl has
# written the rest of the page (curl then gets EPIPE).
curl -sf "$base/" -o "$tmp/index.html" || fail "GET / failed"
grep -q "<title>" "$tmp/index.html" || fail "GET / is not the console"
status=$(curl -sf -H "Authorization: Bearer $token" "$base/api/status") || fail "GET /api/status"
grep -q '"state"' <<<"$status" || fail "/api/status has no state: $status"
kill -TERM "$server"
wait "$server" || fail "semvtr serve did not stop cleanly (SIGTERM)"
server=

# Without the package's models the error lists where it looked, the unpacked tree first.
if [[ ! -e $compiled_in/models ]]; then
  rm -rf "$tmp/root/usr/share/semvtr/models"
  if error=$("$semvtr" detect /usr/share/darknet/data/dog.jpg 2>&1); then fail "detect ran without models"; fi
  grep -qF "$tmp/root/usr/share/semvtr/models/ssd_mobilenet_v2_coco_lean.onnx (the executable's ../share/semvtr)" \
    <<<"$error" || fail "the error does not list the unpacked tree: $error"
fi
echo "installed semvtr detects and serves"
