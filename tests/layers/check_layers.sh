#!/usr/bin/env bash
# The layer rules of ARCHITECTURE.md, checked on the sources: every arrow points down.
#   1 pure libraries (twin/, designer/socp/, designer/core/): no middleware header, no file opened,
#     nothing from a higher layer;
#   messages (idl/*.h): nothing from designer/, stage_sim/, monitor/; nodes: no Fast DDS header;
#   designer/ never includes monitor/.
# Prints one line per violation (FILE:LINE: what) and exits 1 if there is any.
set -u
root=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
cd "$root" || exit 2
fail=0
check() {  # check <description> <regex> <files...>
  local what=$1 re=$2; shift 2
  local hits
  hits=$(grep -nE "$re" "$@" /dev/null 2>/dev/null || true)
  if [ -n "$hits" ]; then
    while IFS= read -r h; do echo "$h: $what"; done <<< "$hits"
    fail=1
  fi
}
src() { find "$@" -maxdepth 1 -type f \( -name '*.h' -o -name '*.cpp' \) | sort; }

pure=$(src twin designer/socp designer/core)
[ -n "$pure" ] || { echo "check_layers: no sources found under $root"; exit 2; }
check "middleware header in a pure library" '#include *[<"](fastdds|fastrtps|fastcdr|dds/|scantwin_msgs)' $pure
check "file opened in a pure library" 'std::(i|o)?fstream|\bfopen *\(|\bopen *\(.*O_' $pure
check "higher layer included by a pure library" \
  '#include *"(twin/io|designer/(io|report|node|app)|idl|stage_sim|monitor)/' $pure
check "designer/ includes monitor/" '#include *"monitor/' $(find designer -type f \( -name '*.h' -o -name '*.cpp' \))
check "the message layer includes a node or an app" '#include *"(designer|stage_sim|monitor)/' $(src idl)
check "Fast DDS header in a node" '#include *[<"](fastdds|fastrtps|fastcdr|idl/fastdds)' \
  $(src designer/node stage_sim/node monitor/node)
if [ $fail -eq 0 ]; then echo "layers: every arrow points down"; fi
exit $fail
