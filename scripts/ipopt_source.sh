#!/usr/bin/env bash
# Brings Ipopt's Debian source archive (coinor-ipopt_VERSION.orig.tar.gz, for the plug-in headers
# our LDL^T linear solver needs; Debian's coinor-libipopt-dev does not install them) into
# build/ipopt-source/ with the package client, `apt-get source --download-only`, and prints the
# archive's path on stdout. The version is that of the installed coinor-libipopt-dev. apt needs
# the system's own package sources enabled for source packages: this adds, once, a file of ours
# (/etc/apt/sources.list.d/morphdrone-deb-src.sources) with the same archives, suites and
# components as the system's Debian entries, as `Types: deb-src`. CMake checks the archive's
# SHA-256 (cmake/IpoptPluginHeaders.cmake). Messages go to stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
cache="$PWD/build/ipopt-source"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi

version=$(dpkg-query -W -f='${source:Upstream-Version}' coinor-libipopt-dev 2>/dev/null || true)
source_version=$(dpkg-query -W -f='${source:Version}' coinor-libipopt-dev 2>/dev/null || true)
if [ -z "$version" ]; then
  echo "ipopt_source.sh: coinor-libipopt-dev is not installed (bash scripts/install_system_deps.sh)" >&2
  exit 1
fi
archive="$cache/coinor-ipopt_${version}.orig.tar.gz"
if [ -s "$archive" ]; then
  echo "$archive"
  exit 0
fi

# deb-src entries mirroring the system's Debian entries: stanzas (deb822) or lines (one-line
# format) for this release's suites (codename, codename-updates, codename-security, ...) signed
# by Debian's archive key or by the default keyring; other vendors' repositories are left out
# since many publish no sources.
codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
ours=/etc/apt/sources.list.d/morphdrone-deb-src.sources
entries=$(CODENAME="$codename" OURS="$ours" python3 - <<'EOF'
import glob, os, re

codename, ours = os.environ["CODENAME"], os.environ["OURS"]

def ours_suite(suite: str) -> bool:
    return bool(codename) and (suite == codename or suite.startswith(codename + "-"))

def debian_key(signed_by: str) -> bool:
    return not signed_by or "debian-archive-keyring" in signed_by

stanzas = []
for path in sorted(glob.glob("/etc/apt/sources.list.d/*.sources")):
    if path == ours:
        continue
    for block in re.split(r"\n\s*\n", open(path, encoding="utf-8").read()):
        fields, key = {}, None
        for line in block.splitlines():
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            if line[0] in " \t" and key:
                fields[key] += " " + line.strip()
                continue
            key, _, value = line.partition(":")
            key = key.strip().lower()
            fields[key] = value.strip()
        if "deb" not in fields.get("types", "").split():
            continue
        if fields.get("enabled", "yes").lower() == "no":
            continue
        suites = [s for s in fields.get("suites", "").split() if ours_suite(s)]
        if not suites or not debian_key(fields.get("signed-by", "")):
            continue
        stanza = [f"Types: deb-src", f"URIs: {fields['uris']}", f"Suites: {' '.join(suites)}",
                  f"Components: {fields.get('components', 'main')}"]
        if fields.get("signed-by"):
            stanza.append(f"Signed-By: {fields['signed-by']}")
        stanzas.append("\n".join(stanza))
lists = ["/etc/apt/sources.list", *sorted(glob.glob("/etc/apt/sources.list.d/*.list"))]
for path in lists:
    if not os.path.exists(path):
        continue
    for line in open(path, encoding="utf-8"):
        words = line.split("#", 1)[0].split()
        if not words or words[0] != "deb":
            continue
        options = ""
        if words[1].startswith("["):
            end = next(i for i, w in enumerate(words) if w.endswith("]"))
            options = " ".join(words[1 : end + 1])[1:-1]
            words = [words[0], *words[end + 1 :]]
        signed_by = re.search(r"signed-by=(\S+)", options)
        uri, suite, components = words[1], words[2], words[3:]
        if not ours_suite(suite) or not debian_key(signed_by.group(1) if signed_by else ""):
            continue
        stanza = [f"Types: deb-src", f"URIs: {uri}", f"Suites: {suite}",
                  f"Components: {' '.join(components) or 'main'}"]
        if signed_by:
            stanza.append(f"Signed-By: {signed_by.group(1)}")
        stanzas.append("\n".join(stanza))
print("\n\n".join(dict.fromkeys(stanzas)))
EOF
)
if [ -z "$entries" ]; then
  echo "ipopt_source.sh: found no Debian '$codename' entries in /etc/apt/sources.list or" \
       "/etc/apt/sources.list.d/*.sources to enable for source packages" >&2
  exit 1
fi
content="# Written by morphdrone's scripts/ipopt_source.sh: the system's Debian archives, enabled
# for source packages (apt-get source coinor-ipopt). Safe to remove.
$entries"
if [ ! -f "$ours" ] || [ "$(cat "$ours")" != "$content" ]; then
  echo "ipopt_source.sh: enabling the system's Debian archives for source packages in $ours" >&2
  printf '%s\n' "$content" | $SUDO tee "$ours" >/dev/null
  $SUDO apt-get update -qq
elif ! apt-get source --download-only --print-uris "coinor-ipopt=$source_version" >/dev/null 2>&1; then
  $SUDO apt-get update -qq
fi

mkdir -p "$cache"
echo "ipopt_source.sh: apt-get source --download-only coinor-ipopt=$source_version" >&2
(cd "$cache" && apt-get source --download-only -qq "coinor-ipopt=$source_version" >&2)
if [ ! -s "$archive" ]; then
  echo "ipopt_source.sh: apt-get source left no $archive" >&2
  exit 1
fi
echo "$archive"
