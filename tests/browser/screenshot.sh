#!/usr/bin/env bash
# Renders the report pages of the bundled samples in a real browser (headless
# Chromium) and writes a screenshot of each, to be looked at.
#
#   tests/browser/screenshot.sh [OUT_DIR]      (default target/browser)
#
# The pages are the ones the watcher writes: tests/pages.rs runs it on a copy of
# samples/ and keeps its reports/ in target/tmp/pages/. Each page is opened from
# the disk with the network off; the script checks that the browser's DOM holds as
# many figures as the file, and that the browser logged no error. Not part of
# `cargo test` (which needs no browser). Needs Debian's chromium
# (apt-get install -y chromium).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-target/browser}
width=${WIDTH:-1200}
height=${HEIGHT:-3200}
command -v chromium >/dev/null || { echo "chromium is not installed (apt-get install -y chromium)" >&2; exit 2; }
cargo test --quiet --test pages every_sample_session >/dev/null
pages=target/tmp/pages
mkdir -p "$out"
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
chrome() {
  chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$profile" \
    --proxy-server=127.0.0.1:9 --enable-logging=stderr "$@" 2>"$profile/log"
}
failed=0
count=0
while IFS= read -r page; do
  name=$(echo "${page#"$pages"/}" | tr / _)
  name=${name%.html}
  url="file://$(realpath "$page")"
  chrome --screenshot="$out/$name.png" --window-size="$width,$height" "$url" >/dev/null
  in_file=$(grep -o '<svg ' "$page" | wc -l)
  in_dom=$(chrome --dump-dom "$url" | grep -o '<svg ' | wc -l)
  errors=$(grep -c 'CONSOLE.*ERROR\|Uncaught' "$profile/log" || true)
  if [ "$in_file" -ne "$in_dom" ] || [ "$errors" -ne 0 ]; then
    echo "$page: $in_dom of $in_file figures in the browser, $errors errors" >&2
    failed=1
  fi
  count=$((count + 1))
  echo "$out/$name.png  ($in_dom figures)"
done < <(find "$pages" -name '*.html' | sort)
[ "$count" -gt 0 ] || { echo "no pages in $pages" >&2; exit 1; }
exit "$failed"
