# Sourced by the pipeline scripts (scripts/transfer.sh, scripts/paper/*.sh) after setting `root`: sets
# `bin` to the directory of the tools, building them first (scripts/build.sh, into build/; the tools only,
# not the tests) unless MANIP_BIN names tools built elsewhere.
if [ -z "${MANIP_BIN:-}" ]; then
  MANIP_TARGET="manip-import manip-track manip-fit manip-regress manip-compare manip-info manip-merge" "$root/scripts/build.sh" "$root/build"
  MANIP_BIN=$root/build/tools
fi
bin=$MANIP_BIN
