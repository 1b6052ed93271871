#!/usr/bin/env bash
# CI: install LIGGGHTS-PUBLIC 3.8 (Debian package `liggghts`, built with the system OpenMPI)
# for the second-engine tests (tests/test_liggghts.py skip when `liggghts` is missing).
set -euo pipefail
if command -v liggghts >/dev/null; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq liggghts >/dev/null
command -v liggghts >/dev/null
