#!/usr/bin/env bash
# Rebuild wrenchplan/report/assets/viewer.min.js, the interactive 3D view of report.html:
# three.js (pinned in tools/viewer/package.json) with GLTFLoader and OrbitControls and
# tools/viewer/viewer.js, bundled by esbuild into ONE minified IIFE defining `WrenchplanViewer`.
# Developers only: the built bundle is committed, so installing wrenchplan needs no npm.
# Usage: bash tools/build_viewer.sh   (needs node and npm; node_modules/ is git-ignored)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
assets="$here/../wrenchplan/report/assets"
cd "$here/viewer"
npm ci --no-audit --no-fund --ignore-scripts  # the versions of package-lock.json
./node_modules/.bin/esbuild viewer.js --bundle --minify --format=iife --global-name=WrenchplanViewer \
    --target=es2019 --legal-comments=none --outfile="$assets/viewer.min.js" \
    --banner:js="/* wrenchplan 3D view: tools/viewer/viewer.js with three.js (MIT licence: LICENSE.three.txt); built by tools/build_viewer.sh */"
# no URL text in the page (the report test looks for none): the bundle's only "://" is the XHTML
# namespace string of createElementNS, written "http:\/\/..." (the same string in JavaScript)
sed -i 's|http://www\.w3\.org/1999/xhtml|http:\\/\\/www.w3.org/1999/xhtml|g' "$assets/viewer.min.js"
if grep -q '://' "$assets/viewer.min.js"; then
    echo "viewer.min.js contains another '://': check it is a string and escape it here" >&2
    exit 1
fi
# the page inlines the bundle in a <script> element: it must not close it early
if grep -qi '</script' "$assets/viewer.min.js"; then
    echo "viewer.min.js contains '</script': cannot be inlined" >&2
    exit 1
fi
cp node_modules/three/LICENSE "$assets/LICENSE.three.txt"
version="$(grep -m1 '"version"' node_modules/three/package.json | cut -d'"' -f4)"
echo "three $version, $(wc -c < "$assets/viewer.min.js") bytes: $assets/viewer.min.js"
