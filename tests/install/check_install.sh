#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds a project outside the tree against it
# with find_package(shearcell), runs it, and checks that the installed programs and the
# Python client carry the one version of the root VERSION file.
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
version=$(cat "$source/VERSION")
"$work/prefix/bin/shearcell" --version | grep -q "shearcell $version+" ||
  { echo "installed shearcell --version: $("$work/prefix/bin/shearcell" --version), want $version"; exit 1; }
[ -x "$work/prefix/bin/shearcelld" ] || { echo "shearcelld not installed"; exit 1; }
cmake -S "$source/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"
python_version=$(PYTHONPATH="$source/client/python" /usr/bin/python3 -c 'import shearcell; print(shearcell.__version__)')
[ "$python_version" = "$version" ] || { echo "Python client $python_version, VERSION $version"; exit 1; }
echo "install: prefix, find_package(shearcell) consumer and versions ($version) all good"
