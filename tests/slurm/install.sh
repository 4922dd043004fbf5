#!/usr/bin/env bash
# Installs what tests/slurm.rs needs: Debian's Slurm daemons and client, and munge (seconds on
# this machine type; no systemd is used: tests/slurm/cluster.sh starts the daemons itself).
set -euo pipefail
pkgs=(slurmctld slurmd slurm-client munge)
if command -v slurmctld >/dev/null 2>&1 && command -v slurmd >/dev/null 2>&1 \
    && command -v sbatch >/dev/null 2>&1 && command -v munged >/dev/null 2>&1; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y --no-install-recommends "${pkgs[@]}" \
    || { apt-get update && apt-get install -y --no-install-recommends "${pkgs[@]}"; }
