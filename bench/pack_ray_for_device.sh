#!/usr/bin/env bash
# Ray for the GPU machine, within its 64 MiB carry: Ray 2.60's wheel is 79 MB, so this
# repacks it without the Java jar, RLlib, Data, Serve, LLM, Train, Tune and the
# dashboard's web client (39 MB), and adds the wheels Ray needs, into .rayd/whl.
#   bash bench/pack_ray_for_device.sh
# Then carry [".device", ".rayd"] (move the viewer's wheels out of .device/whl first:
# imgui-bundle and pyglm alone are 35 MB), and after `source .device/on-device.sh;` run
#   python3 -m pip install -q --no-index --no-deps --no-compile --target /tmp/site .rayd/whl/*.whl
# It ran `bench/batch_scaling.py --executors ray` on an H200 on 2026-12-21 (docs/scaling.md).
set -euo pipefail
root=$(git rev-parse --show-toplevel); cd "$root"
grep -qx '/.rayd/' .git/info/exclude 2>/dev/null || echo '/.rayd/' >> .git/info/exclude
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
get() { python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 \
  --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 \
  --platform manylinux2014_x86_64 --platform manylinux1_x86_64 -d "$@"; }
get "$work" ray==2.60.0
(cd "$work" && mkdir x && cd x && unzip -q ../ray-*.whl && \
  rm -rf ray/jars ray/rllib ray/data ray/serve ray/llm ray/train ray/tune ray/dashboard/client/build && \
  python3 -c "import os; r='ray-2.60.0.dist-info/RECORD'; \
l=[x for x in open(r) if os.path.exists(x.split(',')[0])]; open(r,'w').writelines(l)" && \
  zip -q -r -9 ../stripped.whl ray ray-2.60.0.dist-info)
mkdir -p .rayd/whl
cp "$work/stripped.whl" .rayd/whl/ray-2.60.0-cp312-cp312-manylinux2014_x86_64.whl
get .rayd/whl click filelock jsonschema attrs jsonschema-specifications referencing rpds-py \
  msgpack packaging protobuf pyyaml requests certifi idna urllib3 charset-normalizer
du -sh .rayd
