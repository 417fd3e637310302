#!/usr/bin/env bash
# Every struct of the IDL is annotated @final on the line before it (docs/cyclonedds.md: the types'
# extensibility is part of the wire promise; a struct without it would be appendable for an idlc
# default of -x appendable, and XCDR2 readers would expect a delimiter header).
# Prints one line per struct without it and exits 1 if there is any.
idl=${1:?usage: check_idl_promise.sh IDL}
awk -v f="$idl" '
  /^[[:space:]]*struct[[:space:]]/ { n++; if (prev !~ /^[[:space:]]*@final[[:space:]]*$/) { print f ":" NR ": struct without @final: " $0; bad++ } }
  NF { prev = $0 }
  END { if (n == 0) { print f ": no struct found"; exit 2 } if (bad) exit 1; print n " structs, every one @final" }
' "$idl"
