#!/usr/bin/env bash
# deploy/pki.sh: the DDS-Security PKI of a Colocate deployment (Fast DDS 2.9 builtin plugins
# PKI-DH, Access-Permissions, AES-GCM-GMAC), made with openssl only.
#
#   deploy/pki.sh [--days N] [--not-before T --not-after T] DIR [NAME:ROLE ...]
#   deploy/pki.sh [--days N] DIR --rotate NAME
#   deploy/pki.sh DIR --revoke NAME
#
# Without NAME:ROLE arguments the identities are server:server admin:admin recorder:recorder
# app:app. ROLE is one of
#   server    publishes every reply, ack, state and status topic; reads every request topic
#   admin     history, result get, activate, rollback, plus everything a recorder may
#   recorder  ingest and solve requests, their replies, plus everything an app may
#   app       read only: user profiles, device state, server status
# Re-running on an existing DIR keeps its CA and every identity already there; a NAME given
# again with another ROLE gets a new certificate (the role is in its subject) and permissions,
# and its old certificate is revoked (so the old, wider permissions document cannot be used
# with it). --rotate NAME issues a new key, certificate and permissions for NAME (same role)
# and revokes the old certificate. --revoke NAME revokes NAME's certificate: DIR/ca/crl.pem is
# re-issued and copied into every identity directory; processes read it at start.
# --days N: validity of new certificates and permissions documents (default 365; the CA 3650).
# --not-before / --not-after YYYYMMDDHHMMSSZ: explicit validity (for tests of expiry).
#
# Output layout (every path under DIR):
#   ca/ca.key.pem         the CA's private key (keep it off the workbench machines)
#   ca/ca.cert.pem        the CA certificate: identity CA and permissions CA
#   ca/crl.pem            the CA's certificate revocation list (always present, maybe empty)
#   ca/index.txt, ca/serial, ca/crlnumber, ca/openssl.cnf, ca/issued/   openssl ca's records
#   governance.xml        the domain governance (what is protected how), and
#   governance.p7s        the same signed by the CA (S/MIME)
#   NAME/                 one directory per identity, everything a process needs
#                         (`--security DIR/NAME`); copy it alone to the host that runs NAME:
#     identity.key.pem    NAME's private key (0600)
#     identity.cert.pem   NAME's certificate, subject CN=NAME,OU=ROLE,O=Colocate
#     ca.cert.pem         copy of ca/ca.cert.pem
#     governance.p7s      copy of governance.p7s
#     permissions.xml     NAME's grant (its role's topics), and
#     permissions.p7s     the same signed by the CA (S/MIME)
#     crl.pem             copy of ca/crl.pem
#     role                the role, one word
#
# What the builtin plugins can and cannot enforce (Fast DDS 2.9): rights are per topic and
# partition, per identity; they cannot say "only its own users' sessions" or "only replies to
# its own requests" (those are payload contents; colocate-server --recorder-users ties
# recorder identities to users on the server, see server/README.md). A permissions document stays valid until its
# not_after even after a new one is issued, and Fast DDS 2.9 has no permissions CRL: reduced
# rights take effect only through expiry, a revoked certificate (this script revokes the old
# certificate whenever a role changes, and the role is in the subject the grant names), or a
# new CA.
set -euo pipefail

die() {
  echo "pki.sh: $*" >&2
  exit 2
}
usage() {
  sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'
}

days=365
not_before=""
not_after=""
rotate=""
revoke=""
dir=""
specs=()
while (($#)); do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --days)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || die "--days needs a positive whole number of days"
      days="$2"; shift 2 ;;
    --not-before)
      [[ $# -ge 2 && "$2" =~ ^[0-9]{14}Z$ ]] || die "--not-before needs YYYYMMDDHHMMSSZ"
      not_before="$2"; shift 2 ;;
    --not-after)
      [[ $# -ge 2 && "$2" =~ ^[0-9]{14}Z$ ]] || die "--not-after needs YYYYMMDDHHMMSSZ"
      not_after="$2"; shift 2 ;;
    --rotate)
      [[ $# -ge 2 ]] || die "--rotate needs a NAME"
      rotate="$2"; shift 2 ;;
    --revoke)
      [[ $# -ge 2 ]] || die "--revoke needs a NAME"
      revoke="$2"; shift 2 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *)
      if [[ -z "$dir" ]]; then dir="$1"; else specs+=("$1"); fi
      shift ;;
  esac
done
[[ -n "$dir" ]] || die "no DIR given (see --help)"
[[ -n "$not_before" && -z "$not_after" || -z "$not_before" && -n "$not_after" ]] &&
  die "--not-before and --not-after go together"
[[ -n "$rotate" && -n "$revoke" ]] && die "--rotate and --revoke are separate runs"
if [[ -n "$rotate" || -n "$revoke" ]] && ((${#specs[@]})); then
  die "--rotate/--revoke take no NAME:ROLE arguments"
fi
valid_role() { [[ "$1" =~ ^(server|admin|recorder|app)$ ]]; }
valid_name() { [[ "$1" =~ ^[A-Za-z0-9][A-Za-z0-9_.-]{0,62}$ && "$1" != "ca" ]]; }
if [[ -z "$rotate" && -z "$revoke" ]] && ! ((${#specs[@]})); then
  specs=(server:server admin:admin recorder:recorder app:app)
fi
for spec in "${specs[@]}"; do
  [[ "$spec" == *:* ]] || die "'$spec' is not NAME:ROLE"
  name="${spec%%:*}"
  role="${spec#*:}"
  valid_name "$name" || die "identity name '$name' must be 1-63 letters, digits, '.', '_' or '-' (not 'ca')"
  valid_role "$role" || die "role '$role' of '$name' must be server, admin, recorder or app"
done
command -v openssl >/dev/null || die "openssl is not installed (apt-get install openssl)"

mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
ca="$dir/ca"


# --- the CA (made once; kept on re-runs) -------------------------------------------------------
make_ca() {
  mkdir -p "$ca/issued"
  chmod 700 "$ca"
  cat >"$ca/openssl.cnf" <<EOF
[ ca ]
default_ca = colocate_ca
[ colocate_ca ]
dir = $ca
database = \$dir/index.txt
serial = \$dir/serial
crlnumber = \$dir/crlnumber
new_certs_dir = \$dir/issued
certificate = \$dir/ca.cert.pem
private_key = \$dir/ca.key.pem
default_md = sha256
default_crl_days = 3650
policy = policy_any
unique_subject = no
copy_extensions = none
[ policy_any ]
organizationName = optional
organizationalUnitName = optional
commonName = supplied
[ req ]
distinguished_name = dn
prompt = no
[ dn ]
CN = Colocate CA
O = Colocate
[ v3_ca ]
basicConstraints = critical, CA:true
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[ v3_identity ]
basicConstraints = critical, CA:false
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF
  : >"$ca/index.txt"
  echo "unique_subject = no" >"$ca/index.txt.attr"
  openssl rand -hex 8 >"$ca/serial"
  echo 01 >"$ca/crlnumber"
  openssl ecparam -name prime256v1 -genkey -noout -out "$ca/ca.key.pem" 2>/dev/null
  chmod 600 "$ca/ca.key.pem"
  openssl req -config "$ca/openssl.cnf" -new -x509 -sha256 -days 3650 -key "$ca/ca.key.pem" \
    -extensions v3_ca -out "$ca/ca.cert.pem"
  make_crl
}

make_crl() {
  openssl ca -config "$ca/openssl.cnf" -gencrl -out "$ca/crl.pem" -batch 2>/dev/null
  for id in "$dir"/*/role; do
    [[ -e "$id" ]] && cp "$ca/crl.pem" "$(dirname "$id")/crl.pem"
  done
  return 0
}

# S/MIME signature by the CA, as the builtin Access-Permissions plugin reads it.
sign() {
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ca/ca.cert.pem" \
    -inkey "$ca/ca.key.pem"
}

# --- governance ----------------------------------------------------------------------------------
# Discovery and liveliness are encrypted, unauthenticated participants are refused, every topic
# needs permissions to read and write. Requests and replies (ingest, solve, administration) are
# encrypted; the state topics (profiles, device state, server status) are signed, so anyone
# authenticated may read them and nobody can forge them. Anything else is encrypted.
topic_rule() {  # expression data_kind
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$2</metadata_protection_kind>
          <data_protection_kind>$2</data_protection_kind>
        </topic_rule>
EOF
}

make_governance() {
  {
    cat <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
EOF
    for t in rq/IngestRequest rr/IngestReply rq/SolveRequest rr/SolveReply rq/HistoryRequest \
      rr/HistoryReply rq/ResultGetRequest rr/ResultGetReply rq/ActivateRequest \
      rr/ActivateReply rq/RollbackRequest rr/RollbackReply; do
      topic_rule "$t" ENCRYPT
    done
    for t in colocate/UserProfile colocate/DeviceState colocate/ServerStatus; do
      topic_rule "$t" SIGN
    done
    topic_rule "*" ENCRYPT
    cat <<'EOF'
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  } >"$dir/governance.xml"
  sign "$dir/governance.xml" "$dir/governance.p7s"
}

# --- permissions ---------------------------------------------------------------------------------
topics_xml() {  # topic...
  local t
  echo "            <topics>"
  for t in "$@"; do echo "              <topic>$t</topic>"; done
  echo "            </topics>"
  # Every partition, the default (empty) one included: without a partitions element the
  # builtin plugin allows only the default partition.
  echo "            <partitions><partition>*</partition></partitions>"
}

publish_topics() {
  case "$1" in
    server) echo "rr/* colocate/UserProfile colocate/DeviceState colocate/ServerStatus" ;;
    admin) echo "rq/IngestRequest rq/SolveRequest rq/HistoryRequest rq/ResultGetRequest" \
      "rq/ActivateRequest rq/RollbackRequest" ;;
    recorder) echo "rq/IngestRequest rq/SolveRequest" ;;
    app) echo "" ;;
  esac
}
subscribe_topics() {
  local state="colocate/UserProfile colocate/DeviceState colocate/ServerStatus"
  case "$1" in
    server) echo "rq/* $state" ;;
    admin) echo "rr/IngestReply rr/SolveReply rr/HistoryReply rr/ResultGetReply" \
      "rr/ActivateReply rr/RollbackReply $state" ;;
    recorder) echo "rr/IngestReply rr/SolveReply $state" ;;
    app) echo "$state" ;;
  esac
}

# openssl's YYYYMMDDHHMMSSZ as the permissions' xs:dateTime.
xml_time() { echo "${1:0:4}-${1:4:2}-${1:6:2}T${1:8:2}:${1:10:2}:${1:12:2}Z"; }

make_permissions() {  # name role subject not_before not_after
  local name="$1" role="$2" subject="$3" from to pub sub
  from="$(xml_time "$4")"
  to="$(xml_time "$5")"
  pub="$(publish_topics "$role")"
  sub="$(subscribe_topics "$role")"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="colocate_${role}_${name}">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$from</not_before>
        <not_after>$to</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>232</max></id_range>
        </domains>
EOF
    if [[ -n "$pub" ]]; then
      echo "        <publish>"
      # shellcheck disable=SC2086
      topics_xml $pub
      echo "        </publish>"
    fi
    echo "        <subscribe>"
    # shellcheck disable=SC2086
    topics_xml $sub
    echo "        </subscribe>"
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/$name/permissions.xml"
  sign "$dir/$name/permissions.xml" "$dir/$name/permissions.p7s"
}

# The validity of a new certificate / permissions document: openssl's YYYYMMDDHHMMSSZ pair.
validity() {
  if [[ -n "$not_before" ]]; then
    echo "$not_before $not_after"
  else
    echo "$(date -u +%Y%m%d%H%M%SZ) $(date -u -d "+$days days" +%Y%m%d%H%M%SZ)"
  fi
}

# openssl's messages of one revocation: a file of mktemp's (unpredictable name, created 0600 and
# never through an existing path, so nobody can point it at a file of theirs), removed on exit.
revoke_log=""
trap 'rm -f "$revoke_log"' EXIT
revoke_cert() {  # cert file
  [[ -f "$1" ]] || return 0
  revoke_log="$(mktemp "${TMPDIR:-/tmp}/pki-revoke.XXXXXXXX")" ||
    die "cannot make a temporary file in ${TMPDIR:-/tmp}"
  if ! openssl ca -config "$ca/openssl.cnf" -revoke "$1" -batch 2>"$revoke_log"; then
    grep -q "Already revoked" "$revoke_log" || { cat "$revoke_log" >&2; exit 1; }
  fi
  rm -f "$revoke_log"
  revoke_log=""
}

issue() {  # name role: a new key, certificate and permissions
  local name="$1" role="$2" subject from to
  read -r from to <<<"$(validity)"
  mkdir -p "$dir/$name"
  chmod 700 "$dir/$name"
  local tmp="$dir/$name/.new"
  rm -rf "$tmp"
  mkdir "$tmp"
  openssl ecparam -name prime256v1 -genkey -noout -out "$tmp/identity.key.pem" 2>/dev/null
  chmod 600 "$tmp/identity.key.pem"
  openssl req -new -key "$tmp/identity.key.pem" -subj "/O=Colocate/OU=$role/CN=$name" \
    -out "$tmp/identity.csr" 2>/dev/null
  openssl ca -config "$ca/openssl.cnf" -batch -notext -extensions v3_identity \
    -startdate "$from" -enddate "$to" -in "$tmp/identity.csr" \
    -out "$tmp/identity.cert.pem" 2>/dev/null ||
    die "openssl ca refused to issue the certificate of '$name'"
  # The old certificate is revoked once the new one exists.
  revoke_cert "$dir/$name/identity.cert.pem"
  mv "$tmp/identity.key.pem" "$tmp/identity.cert.pem" "$dir/$name/"
  rm -rf "$tmp"
  echo "$role" >"$dir/$name/role"
  subject="$(openssl x509 -in "$dir/$name/identity.cert.pem" -noout -subject -nameopt RFC2253 |
    sed 's/^subject=//')"
  make_permissions "$name" "$role" "$subject" "$from" "$to"
  cp "$ca/ca.cert.pem" "$dir/$name/ca.cert.pem"
  cp "$dir/governance.p7s" "$dir/$name/governance.p7s"
  echo "pki.sh: $dir/$name: $subject, valid $(xml_time "$from") .. $(xml_time "$to")"
}

if [[ ! -f "$ca/ca.cert.pem" ]]; then
  [[ -n "$rotate" || -n "$revoke" ]] && die "'$dir' has no CA (ca/ca.cert.pem): nothing to rotate or revoke"
  make_ca
  make_governance
  echo "pki.sh: new CA $ca/ca.cert.pem"
elif [[ ! -f "$ca/ca.key.pem" || ! -f "$ca/openssl.cnf" || ! -f "$dir/governance.p7s" ]]; then
  die "'$dir' has ca/ca.cert.pem but not its key, openssl.cnf or governance.p7s: not a pki.sh directory"
fi

if [[ -n "$revoke" ]]; then
  [[ -f "$dir/$revoke/identity.cert.pem" ]] || die "no identity '$revoke' in '$dir'"
  revoke_cert "$dir/$revoke/identity.cert.pem"
  make_crl
  echo "pki.sh: revoked $revoke; $ca/crl.pem re-issued (restart the processes to load it)"
  exit 0
fi
if [[ -n "$rotate" ]]; then
  [[ -f "$dir/$rotate/role" ]] || die "no identity '$rotate' in '$dir'"
  issue "$rotate" "$(cat "$dir/$rotate/role")"
  make_crl
  exit 0
fi

for spec in "${specs[@]}"; do
  name="${spec%%:*}"
  role="${spec#*:}"
  if [[ -f "$dir/$name/role" && "$(cat "$dir/$name/role")" == "$role" ]]; then
    echo "pki.sh: $dir/$name: kept ($role)"
    continue
  fi
  issue "$name" "$role"
done
make_crl
