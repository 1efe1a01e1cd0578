#!/usr/bin/env bash
# The GPU bundle's file list (issue 22) and the front end's start-up structure (issue 23), on this build:
#  - scripts/gpu-bundle --binaries-only puts vxp, gl-probe and gl-tests with their libraries into a folder;
#    scripts/bundle/check-closure finds every library each ELF file needs inside it, and the bundle's vxp runs in an
#    empty environment (--version, --json inspect of a package);
#  - with one library taken out of the folder, both readings of check-closure fail naming it: the check can fail,
#    so a file list that misses a library a binary needs fails here (on this machine the program itself would still
#    start, from the host's copy: that is why the check reads the files rather than running them);
#  - the front end links neither OpenImageIO nor OpenVDB nor tinygltf/Draco, and --version and inspect need no
#    module; a pipeline command without its module is an environment error (exit 3) naming the module.
#   bundle_closure_test.sh SOURCE_DIR BUILD_DIR WORK_DIR SAMPLE_WRITER
set -euo pipefail
source_dir=$1 build_dir=$2 work=$3 sample_writer=$4
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
bundle=$work/bundle
bash "$source_dir/scripts/gpu-bundle" "$bundle" --binaries-only --no-build --build-dir "$build_dir" --max-mib 40
bash "$source_dir/scripts/bundle/check-closure" "$bundle" || fail "check-closure found libraries outside the bundle"

"$sample_writer" "$work/sample.vxp"
version=$(env -i "$bundle/bin/vxp" --version) || fail "the bundle's vxp --version did not run"
[ -n "$version" ] || fail "vxp --version printed nothing"
env -i "$bundle/bin/vxp" --json inspect "$work/sample.vxp" >"$work/inspect.json" || fail "the bundle's vxp inspect failed"
grep -q '"sections"' "$work/inspect.json" || fail "vxp --json inspect printed no sections: $(head -c 300 "$work/inspect.json")"
set +e
env -i "$bundle/bin/vxp" convert "$work/none.obj" -o "$work/none.vxp" 2>"$work/convert.err"
code=$?
set -e
[ $code -eq 3 ] || fail "convert without the pipeline module exited $code, expected 3"
grep -q "vxp-pipeline.so" "$work/convert.err" || fail "the missing module's message does not name it: $(cat "$work/convert.err")"

# Take one library the programs need out of the bundle: both readings of check-closure must fail.
mv "$bundle/lib/libzstd.so.1" "$work/"
if out=$(bash "$source_dir/scripts/bundle/check-closure" "$bundle" 2>&1); then fail "check-closure passed without libzstd.so.1"; fi
grep -q "needs libzstd.so.1" <<<"$out" || fail "check-closure did not name libzstd.so.1 (DT_NEEDED): $out"
grep -q "libzstd.so.1 resolves to\|finds no libzstd.so.1" <<<"$out" || fail "the loader's reading did not name libzstd.so.1: $out"
# The wrapper's loader still finds the host's copy through the system folders: check-closure is what catches it.
mv "$work/libzstd.so.1" "$bundle/lib/"

# The front end's own libraries, and commands that need no module.
needed=$(readelf -d "$build_dir/tools/vxp" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
for heavy in libOpenImageIO libopenvdb libtinygltf libdraco; do
  ! grep -q "^$heavy" <<<"$needed" || fail "build/tools/vxp links $heavy: $needed"
done
VXP_MODULE_DIR=$work/no-modules "$build_dir/tools/vxp" --version >/dev/null || fail "--version needed a module"
VXP_MODULE_DIR=$work/no-modules "$build_dir/tools/vxp" --json inspect "$work/sample.vxp" >/dev/null ||
  fail "inspect needed a module"
echo "bundle closure: $(find "$bundle" -type f | wc -l) files, $(du -sh "$bundle" | cut -f1); checks passed"
