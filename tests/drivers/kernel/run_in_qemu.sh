#!/usr/bin/env bash
# Boots Debian's kernel (linux-image-amd64) under qemu-system-x86_64 with a busybox initramfs,
# loads vcan, can-raw, i2c-dev and i2c-stub (chip_addr=0x60,0x70), and runs the Linux-backend
# tests of the given test executable against vcan0 and the stub bus. Software emulation, no KVM
# needed. Exit codes: the tests' result (0 pass), 4 = skipped (qemu, kernel or busybox missing).
#   run_in_qemu.sh <path to drivers_tests>
set -euo pipefail
tests_exe=$(readlink -f "$1")

skip() { echo "SKIPPED: $*"; exit 4; }
command -v qemu-system-x86_64 >/dev/null || skip "qemu-system-x86_64 not installed (package qemu-system-x86)"
busybox=$(command -v busybox || true)
[[ -n $busybox ]] || skip "busybox not installed (package busybox-static)"
# The initramfs carries no libraries for it: it must be the static build.
ldd "$busybox" >/dev/null 2>&1 && skip "$busybox is dynamically linked (package busybox-static)"
# An installed kernel, or the one scripts/setup --kernel unpacked (without installing it).
kernel_root=""
kernel=$(ls -1 /boot/vmlinuz-*-amd64 2>/dev/null | sort -V | tail -n1 || true)
if [[ -z $kernel ]]; then
  kernel_root=/var/cache/rispa/kernel
  kernel=$(ls -1 "$kernel_root"/boot/vmlinuz-*-amd64 2>/dev/null | sort -V | tail -n1 || true)
fi
[[ -n $kernel ]] || skip "no /boot/vmlinuz-*-amd64 nor an unpacked kernel (run scripts/setup --kernel)"
[[ -r $kernel ]] || skip "$kernel not readable"
release=${kernel##*/vmlinuz-}
modules=$kernel_root/lib/modules/$release
[[ -d $modules ]] || skip "no $modules"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$work/root
mkdir -p "$root"/{bin,dev,proc,sys,lib/modules,tmp}
cp "$busybox" "$root/bin/busybox"
for tool in sh mount insmod ip cat ls poweroff sleep echo; do ln -s busybox "$root/bin/$tool"; done

# The test executable and every shared library it needs, at the same paths.
cp "$tests_exe" "$root/drivers_tests"
ldd "$tests_exe" | awk '/=> \//{print $3} /^[ \t]*\/lib/{print $1}' | while read -r lib; do
  mkdir -p "$root$(dirname "$lib")"
  cp -L "$lib" "$root$lib"
done

# Modules in dependency order (modules.dep lists each module's own dependencies).
for m in kernel/net/can/can.ko kernel/net/can/can-raw.ko kernel/drivers/net/can/dev/can-dev.ko \
         kernel/drivers/net/can/vcan.ko kernel/drivers/i2c/i2c-dev.ko kernel/drivers/i2c/i2c-stub.ko; do
  src=$modules/$m
  if [[ -f $src ]]; then cp "$src" "$root/lib/modules/"
  elif [[ -f $src.xz ]]; then xz -dc "$src.xz" > "$root/lib/modules/$(basename "$m")"
  else skip "$release has no $m"
  fi
done

cat > "$root/init" <<'INIT'
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
cd /lib/modules
insmod can.ko && insmod can-raw.ko && insmod can-dev.ko && insmod vcan.ko && insmod i2c-dev.ko \
  && insmod i2c-stub.ko chip_addr=0x60,0x70 || echo "RISPA-RESULT 1 (insmod failed)"
ip link add dev vcan0 type vcan && ip link set vcan0 up || echo "RISPA-RESULT 1 (vcan0 failed)"
bus=""
for a in /sys/class/i2c-adapter/i2c-*; do
  grep -q "stub" "$a/name" 2>/dev/null && bus=/dev/$(basename "$a")
done
cd /
rc=0
for spec in "linux I2C*" "linux CAN*" "linux backends report*"; do
  RISPA_I2C_BUS=$bus RISPA_CAN_IF=vcan0 /drivers_tests --use-colour no "$spec" || rc=$?
done
echo "RISPA-RESULT $rc"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.gz"

log=$work/console.log
timeout 110 qemu-system-x86_64 -m 512 -smp 1 -nographic -no-reboot -nodefaults -serial stdio \
  -kernel "$kernel" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3" > "$log" 2>&1 || true
cat "$log"
result=$(grep -a -o "RISPA-RESULT [0-9]*" "$log" | tail -n1 | awk '{print $2}')
[[ -n $result ]] || { echo "no result from the guest (boot failed or timed out)"; exit 1; }
exit "$result"
