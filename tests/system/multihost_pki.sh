#!/bin/bash
# Adds a Fast DDS discovery server's identity to a ScanTwin PKI folder made by
# `twin security init DIR` (monitor/launcher/security_pki.h), with Debian's openssl:
#   DIR/discovery_server/cert.pem, key.pem, subject.txt   signed by DIR's CA (DIR/ca/openssl.cnf)
#   a grant "scantwin_discovery_server" in DIR/permissions.xml: the domains 0..232, no topic
#   (the server only relays discovery; it creates no DataWriter or DataReader), default DENY;
#   DIR/permissions.p7s signed again by the CA.
# idl/scantwin_discovery_server.xml names these files. docs/deploy-multihost.md explains it.
# Usage: multihost_pki.sh DIR [DAYS]   (exit 2: bad arguments, 1: openssl failed)
set -euo pipefail

dir=${1:-}
days=${2:-30}
if [[ -z "$dir" || ! -f "$dir/ca/openssl.cnf" || ! -f "$dir/permissions.xml" ]]; then
  echo "multihost_pki.sh: '$dir' is not a PKI folder of 'twin security init DIR' (no ca/openssl.cnf or permissions.xml)" >&2
  exit 2
fi
if [[ -e "$dir/discovery_server" ]]; then
  echo "multihost_pki.sh: $dir/discovery_server exists already; an identity is never overwritten" >&2
  exit 2
fi
if ! [[ "$days" =~ ^[1-9][0-9]*$ ]]; then
  echo "multihost_pki.sh: DAYS must be a whole number >= 1, got '$days'" >&2
  exit 2
fi
openssl=/usr/bin/openssl
id="$dir/discovery_server"
log="$dir/openssl.log"
run() {  # run STEP openssl-args...: one line naming the failed step
  local step=$1; shift
  if ! "$openssl" "$@" >>"$log" 2>&1; then
    echo "multihost_pki.sh: openssl $step failed: $(tail -n 1 "$log")" >&2
    exit 1
  fi
}

mkdir -p "$id"
(umask 077 && run "genpkey discovery_server" genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$id/key.pem")
run "req discovery_server" req -new -config "$dir/ca/openssl.cnf" -key "$id/key.pem" \
  -subj "/O=ScanTwin/OU=scantwin discovery server/CN=discovery_server" -out "$id/request.csr"
# Valid from an hour ago, as the role identities (clock differences between hosts).
start=$(date -u -d '-1 hour' +%Y%m%d%H%M%SZ)
end=$(date -u -d "+$days days" +%Y%m%d%H%M%SZ)
run "ca discovery_server" ca -batch -notext -config "$dir/ca/openssl.cnf" -in "$id/request.csr" \
  -out "$id/cert.pem" -startdate "$start" -enddate "$end"
subject=$("$openssl" x509 -in "$id/cert.pem" -noout -subject -nameopt RFC2253)
subject=${subject#subject=}
printf '%s\n' "$subject" >"$id/subject.txt"

# The grant goes before </permissions>; the permissions document is then signed again.
not_before=$(date -u -d '-1 hour' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
grant="    <grant name=\"scantwin_discovery_server\">
      <subject_name>${subject}</subject_name>
      <validity><not_before>${not_before}</not_before><not_after>${not_after}</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
      </allow_rule>
      <default>DENY</default>
    </grant>"
if ! grep -q '^  </permissions>' "$dir/permissions.xml"; then
  echo "multihost_pki.sh: $dir/permissions.xml has no '  </permissions>' line" >&2
  exit 2
fi
tmp="$dir/permissions.xml.new"
awk -v g="$grant" '/^  <\/permissions>/ { print g } { print }' "$dir/permissions.xml" >"$tmp"
mv "$tmp" "$dir/permissions.xml"
run "smime -sign permissions.xml" smime -sign -in "$dir/permissions.xml" -text -out "$dir/permissions.p7s" \
  -signer "$dir/ca.pem" -inkey "$dir/ca_key.pem"
echo "discovery server identity: $id ($subject), valid $days days; permissions.p7s signed again"
