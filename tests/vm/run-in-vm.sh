#!/usr/bin/env bash
# run-in-vm.sh: runs one command inside a small qemu VM whose kernel has SocketCAN and vcan, and
# returns the command's output and exit status. The VM sees the host's whole file system read-only,
# so the command can be any host binary (a test, hil-plant, hil-controller, ...).
#
#   tests/vm/run-in-vm.sh [--timeout S] [--cache DIR] [--env NAME=VALUE]... [--mem MB] [--smp N] -- COMMAND [ARGS...]
#
# Inside the VM: Debian's linux-image-6.1.0-*-amd64 kernel (the version apt offers), vcan0 and vcan1
# up with mtu 72 (CAN FD), lo up, proc/sys/dev/tmp//dev/shm//run mounted, the command run as root in
# the caller's working directory (read-only; write to /tmp, or to $HIL_VM_OUT, a writable folder
# whose files are kept on the host and whose path is printed on stderr).
#
# Exit status: the command's, or 124 (timed out), or 125 (the VM could not be prepared or did not
# boot; the reason is on stderr, on a line starting with "run-in-vm: VM unavailable:").
#
# The kernel package is fetched with `apt-get download` and unpacked with `dpkg -x` into the cache
# (default: build/vm-cache of this checkout), then reused by every later run, without apt. There is no
# KVM here: qemu runs with software emulation (multi-threaded TCG); a boot takes about 3 s.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TIMEOUT=300
CACHE=${HIL_VM_CACHE:-$ROOT/build/vm-cache}
MEM=1024
SMP=2
ENVS=()

say() { printf 'run-in-vm: %s\n' "$*" >&2; }
unavailable() {
  say "VM unavailable: $*"
  exit 125
}

while [ $# -gt 0 ]; do
  case "$1" in
    --timeout) TIMEOUT=${2:?--timeout needs seconds}; shift 2 ;;
    --cache) CACHE=${2:?--cache needs a folder}; shift 2 ;;
    --env) ENVS+=("${2:?--env needs NAME=VALUE}"); shift 2 ;;
    --mem) MEM=${2:?--mem needs MB}; shift 2 ;;
    --smp) SMP=${2:?--smp needs a CPU count}; shift 2 ;;
    --) shift; break ;;
    -h | --help) sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) say "unknown option $1 (the command comes after --)"; exit 2 ;;
  esac
done
[ $# -ge 1 ] || { say "usage: run-in-vm.sh [--timeout S] [--cache DIR] [--env NAME=VALUE]... -- COMMAND [ARGS...]"; exit 2; }

for tool in qemu-system-x86_64 cpio gzip timeout dpkg flock; do
  command -v "$tool" >/dev/null || unavailable "'$tool' is not installed (Debian packages qemu-system-x86, cpio; ./hil test installs them)"
done
BUSYBOX=""
for b in /bin/busybox /usr/bin/busybox; do
  if [ -x "$b" ] && ! ldd "$b" >/dev/null 2>&1; then BUSYBOX=$b; break; fi
done
[ -n "$BUSYBOX" ] || unavailable "no statically linked busybox (Debian package busybox-static)"

mkdir -p "$CACHE" || unavailable "cannot create the cache folder $CACHE"
CACHE=$(cd "$CACHE" && pwd)
case "$CACHE" in *[[:space:]]*) unavailable "the cache path '$CACHE' contains white space" ;; esac

# Modules, in the order they must be loaded (each after the ones it depends on).
MODULES=(can can-raw can-dev vcan virtio virtio_ring virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci
  netfs fscache 9pnet 9pnet_virtio 9p)

# ---- kernel: fetched once into the cache -----------------------------------------------------
KDIR=$CACHE/kernel
prepare_kernel() {
  [ -f "$KDIR/vmlinuz" ] && [ -f "$KDIR/VERSION" ] && return 0
  command -v apt-get >/dev/null && command -v apt-cache >/dev/null ||
    unavailable "no kernel in $KDIR and no apt-get to download one"
  local pkg=""
  find_pkg() {
    pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-6\.1\.0-[0-9]+-amd64$/ {print $2; exit}')
    if [ -z "$pkg" ]; then
      pkg=$(apt-cache search --names-only '^linux-image-6\.1\.0-[0-9]+-amd64$' 2>/dev/null | awk '{print $1}' |
        sort -t- -k4,4n | tail -1)
    fi
  }
  find_pkg
  if [ -z "$pkg" ] && [ "$(id -u)" -eq 0 ]; then
    say "no linux-image-6.1.0-*-amd64 known to apt; running apt-get update"
    apt-get update -q >&2 || true
    find_pkg
  fi
  [ -n "$pkg" ] || unavailable "apt offers no linux-image-6.1.0-*-amd64 package (is this Debian 12 with its package lists?)"
  say "fetching kernel package $pkg into $KDIR (once)"
  local work=$CACHE/kernel.tmp
  rm -rf "$work"
  mkdir -p "$work/deb"
  (cd "$work/deb" && apt-get download "$pkg" >"$work/download.log" 2>&1) ||
    unavailable "apt-get download $pkg failed: $(tail -3 "$work/download.log" 2>/dev/null)"
  dpkg -x "$work"/deb/*.deb "$work/root" || unavailable "dpkg -x of $pkg failed"
  local version
  version=$(ls "$work/root/lib/modules" | head -1)
  mkdir -p "$work/kernel/modules"
  cp "$work/root/boot/vmlinuz-$version" "$work/kernel/vmlinuz"
  local m f
  for m in "${MODULES[@]}"; do
    f=$(find "$work/root/lib/modules/$version" -name "$m.ko" -o -name "$m.ko.xz" -o -name "$m.ko.zst" -o -name "$m.ko.gz" | head -1)
    [ -n "$f" ] || unavailable "module $m is not in $pkg"
    case "$f" in
      *.ko) cp "$f" "$work/kernel/modules/$m.ko" ;;
      *.ko.xz) xz -dc "$f" >"$work/kernel/modules/$m.ko" || unavailable "cannot decompress $f (needs xz)" ;;
      *.ko.zst) zstd -dc "$f" >"$work/kernel/modules/$m.ko" || unavailable "cannot decompress $f (needs zstd)" ;;
      *.ko.gz) gzip -dc "$f" >"$work/kernel/modules/$m.ko" ;;
    esac
  done
  echo "$pkg $version" >"$work/kernel/VERSION"
  rm -rf "$KDIR"
  mv "$work/kernel" "$KDIR"
  rm -rf "$work"  # the unpacked package is ~400 MB; only the kernel and 14 modules are kept
}

# ---- initramfs: busybox, the modules and /init -----------------------------------------------
write_init() {
  cat <<'INIT'
#!/bin/busybox sh
/bin/busybox mkdir -p /proc /sys /dev /host /sbin /usr/bin /usr/sbin
/bin/busybox --install -s
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
echo "hil-vm: booted $(uname -r)"
# Load in the recipe's order; a module whose dependency comes later in the list (virtio needs
# virtio_ring in some 6.1 builds) is retried in the next pass.
todo=$(cat /modules.order)
for pass in 1 2 3 4; do
  left=""
  for m in $todo; do
    insmod "/lib/modules/$m.ko" 2>/tmp-insmod || left="$left $m"
  done
  todo=$left
  [ -z "$todo" ] && break
done
[ -n "$todo" ] && echo "hil-vm: cannot load modules:$todo ($(cat /tmp-insmod))"
ip link set lo up
for i in vcan0 vcan1; do
  ip link add dev "$i" type vcan && ip link set "$i" mtu 72 && ip link set up "$i" || echo "hil-vm: cannot create $i"
done
RUN=""
for x in $(cat /proc/cmdline); do
  case "$x" in hil.run=*) RUN=${x#hil.run=} ;; esac
done
# The guest gets its own writable /tmp and /run; a checkout (and so $RUN) below the host's /tmp or
# /run would be hidden by them, so its top folder there is bound back over the guest's tmpfs.
KEEP=""
case "$RUN" in
  /tmp/*|/run/*) KEEP=$(echo "$RUN" | cut -d/ -f1-3) ;;
esac
if mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=262144 host /host; then
  if [ -n "$KEEP" ]; then mkdir -p /keep && mount -o bind "/host$KEEP" /keep; fi
  mount -t proc proc /host/proc
  mount -t sysfs sys /host/sys
  mount -t devtmpfs dev /host/dev
  mount -t tmpfs tmp /host/tmp
  mkdir -p /host/dev/shm && mount -t tmpfs shm /host/dev/shm
  mount -t tmpfs run /host/run
  if [ -n "$KEEP" ]; then mkdir -p "/host$KEEP" && mount -o bind /keep "/host$KEEP"; fi
fi
if [ -d /host/proc ] && mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 out "/host$RUN"; then
  echo "hil-vm: running"
  chroot /host /bin/sh "$RUN/cmd.sh" >"/host$RUN/output" 2>&1
  echo $? >"/host$RUN/status"
  umount "/host$RUN"
else
  echo "hil-vm: cannot mount the host's file systems over 9p"
fi
sync
poweroff -f
INIT
}

prepare_initramfs() {
  local init_hash
  init_hash=$( (write_init; printf '%s\n' "${MODULES[@]}"; cat "$KDIR/VERSION"; sha256sum "$BUSYBOX") | sha256sum | cut -c1-16)
  INITRD=$CACHE/initramfs-$init_hash.cpio.gz
  [ -f "$INITRD" ] && return 0
  local stage=$CACHE/initramfs.tmp
  rm -rf "$stage"
  mkdir -p "$stage/bin" "$stage/lib/modules"
  cp "$BUSYBOX" "$stage/bin/busybox"
  cp "$KDIR"/modules/*.ko "$stage/lib/modules/"
  printf '%s\n' "${MODULES[@]}" >"$stage/modules.order"
  write_init >"$stage/init"
  chmod +x "$stage/init"
  (cd "$stage" && find . | cpio -o -H newc --quiet | gzip -1) >"$INITRD.tmp" || unavailable "building the initramfs failed"
  mv "$INITRD.tmp" "$INITRD"
  rm -rf "$stage"
  find "$CACHE" -maxdepth 1 -name 'initramfs-*.cpio.gz' ! -name "$(basename "$INITRD")" -delete
}

(
  flock 9
  prepare_kernel
) 9>"$CACHE/.lock"
[ -f "$KDIR/vmlinuz" ] || exit 125
exec 9>"$CACHE/.lock"
flock 9
prepare_initramfs
flock -u 9

# ---- one run ---------------------------------------------------------------------------------
mkdir -p "$CACHE/runs"
RUN=$(mktemp -d "$CACHE/runs/run.XXXXXX")
mkdir -p "$RUN/out"
{
  echo '#!/bin/sh'
  echo 'export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/tmp TMPDIR=/tmp'
  printf 'export HIL_VM=1 HIL_VM_OUT=%q\n' "$RUN/out"
  for e in "${ENVS[@]}"; do printf 'export %q\n' "$e"; done
  printf 'cd %q 2>/dev/null || cd /\n' "$PWD"
  printf 'exec'
  printf ' %q' "$@"
  printf '\n'
} >"$RUN/cmd.sh"

set +e
# Multi-threaded TCG (one host thread per vCPU) and -cpu max (a TSC clocksource instead of the
# HPET, newer instruction sets): measured 5x faster on the plant + controller in lockstep than the
# default single-threaded qemu64.
timeout -k 10 "$TIMEOUT" qemu-system-x86_64 -accel tcg,thread=multi -cpu max -smp "$SMP" -m "$MEM" -nodefaults -no-reboot \
  -display none -monitor none -serial "file:$RUN/console.log" \
  -kernel "$KDIR/vmlinuz" -initrd "$INITRD" \
  -append "console=ttyS0 quiet panic=-1 hil.run=$RUN" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap,id=host \
  -virtfs "local,path=$RUN,mount_tag=out,security_model=none,id=out" 2>"$RUN/qemu.log"
QRC=$?
set -e

if [ -f "$RUN/status" ]; then
  cat "$RUN/output"
  RC=$(cat "$RUN/status")
  if [ -n "$(ls -A "$RUN/out")" ]; then say "files the command wrote to \$HIL_VM_OUT are in $RUN/out"; else rm -rf "$RUN"; fi
  exit "$RC"
fi
if [ $QRC -eq 124 ] || [ $QRC -eq 137 ]; then
  [ -f "$RUN/output" ] && cat "$RUN/output"
  say "timed out after ${TIMEOUT}s; console log: $RUN/console.log"
  exit 124
fi
if grep -q "hil-vm: running" "$RUN/console.log" 2>/dev/null; then
  [ -f "$RUN/output" ] && cat "$RUN/output"
  say "the command ended without a status; console log: $RUN/console.log"
  tail -20 "$RUN/console.log" >&2
  exit 1
fi
say "qemu exited with $QRC: $(tail -3 "$RUN/qemu.log" 2>/dev/null)"
tail -20 "$RUN/console.log" >&2 2>/dev/null || true
unavailable "the VM did not boot (console log: $RUN/console.log)"
