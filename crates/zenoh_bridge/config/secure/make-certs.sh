#!/usr/bin/env bash
# Makes a throw-away certificate authority and the certificates of the
# secured set-up (see README.md beside this file): the service's (for
# `localhost` and 127.0.0.1) and one client certificate per name given, whose
# common name is what the access-control rules match (`cert_common_names`).
#
#   make-certs.sh DIR [NAME ...]      (default names: r1 r2 operator)
#
# Writes DIR/ca.pem, DIR/service.{pem,key} and DIR/NAME.{pem,key}. For a real
# fleet use your own CA and keep ca.key off the robots.
set -euo pipefail
dir=${1:?usage: make-certs.sh DIR [NAME ...]}
shift
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(r1 r2 operator)
mkdir -p "$dir"
cd "$dir"
days=30
# A P-256 key in PKCS#8, the form rustls reads.
key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

key ca.key
openssl req -x509 -new -key ca.key -sha256 -days "$days" -subj "/CN=operant test CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
  -out ca.pem

# leaf NAME CN EXTENSIONS
leaf() {
  key "$1.key"
  openssl req -new -key "$1.key" -subj "/CN=$2" -out "$1.csr"
  printf '%s\n' "basicConstraints=critical,CA:FALSE" "keyUsage=critical,digitalSignature" "$3" > "$1.ext"
  openssl x509 -req -in "$1.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -sha256 -days "$days" \
    -extfile "$1.ext" -out "$1.pem" 2>/dev/null
  rm -f "$1.csr" "$1.ext"
}

leaf service localhost "subjectAltName=DNS:localhost,IP:127.0.0.1
extendedKeyUsage=serverAuth,clientAuth"
for n in "${names[@]}"; do
  leaf "$n" "$n" "subjectAltName=DNS:$n
extendedKeyUsage=clientAuth"
done
rm -f ca.srl
echo "certificates in $PWD: ca.pem service.pem ${names[*]/%/.pem}"
