#!/bin/busybox sh
# /init of the vcan-run QEMU guest (packed into the cached initramfs by scripts/vcan-run).
# Loads the 9p and CAN modules, mounts the host's root read-only over 9p, creates vcan0
# and vcan1, chroots into the host tree and runs the command the host wrote into the
# per-run control share. The command's stdout goes to ttyS1 and its stderr to ttyS2 (the
# host maps them onto its own stdout/stderr), so kernel console noise on ttyS0 never mixes
# with the command's output. The exit status is written to the control share and printed
# on ttyS0 after an end marker carrying this run's nonce.
/bin/busybox --install -s /bin
export PATH=/bin:/sbin

mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev

NONCE=none
NRW=0
for arg in $(cat /proc/cmdline); do
  case $arg in
    usv.nonce=*) NONCE=${arg#usv.nonce=} ;;
    usv.nrw=*) NRW=${arg#usv.nrw=} ;;
  esac
done

fail() {
  echo "vcan-run-guest: FAILED: $*" >/dev/ttyS0
  echo "USV-VCAN-RUN-END-$NONCE rc=125" >/dev/ttyS0
  poweroff -f
  sleep 10
}

for m in $(cat /modules.order); do
  insmod "/lib/modules/$m.ko" || fail "insmod $m"
done

mkdir -p /host /ctl
mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=512000,cache=loose hostroot /host \
  || fail "mount of the host root (9p)"
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 ctl /ctl || fail "mount of the control share"
[ -r /ctl/cmd.sh ] || fail "no /ctl/cmd.sh"

mount -t proc proc /host/proc || fail "proc in chroot"
mount -t sysfs sys /host/sys || fail "sysfs in chroot"
mount -t devtmpfs dev /host/dev || fail "devtmpfs in chroot"
mkdir -p /host/dev/pts /host/dev/shm 2>/dev/null
mount -t devpts devpts /host/dev/pts 2>/dev/null
mount -t tmpfs shm /host/dev/shm 2>/dev/null
mount -t tmpfs tmp /host/tmp || fail "tmpfs /tmp"
mount -t tmpfs run /host/run 2>/dev/null
mkdir -p /host/tmp/.vcan-run
cp /ctl/cmd.sh /host/tmp/.vcan-run/cmd.sh

i=0
while [ "$i" -lt "$NRW" ]; do
  dir=$(cat "/ctl/rw$i")
  mkdir -p "/host$dir" 2>/dev/null
  mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 "rw$i" "/host$dir" \
    || fail "writable share $dir"
  i=$((i + 1))
done

# busybox's ip, not the host's over 9p: no binary and libraries to fetch from the share.
for ifc in vcan0 vcan1; do
  ip link add dev $ifc type vcan || fail "ip link add $ifc"
  ip link set up dev $ifc || fail "ip link set up $ifc"
done
ip link set up dev lo 2>/dev/null

# The output ttys stay open for the whole run: every last close and re-open of an 8250
# port re-initialises the UART, which loses bytes. Raw mode: no CR insertion, no echo.
exec 3>/dev/ttyS1 4>/dev/ttyS2
stty raw -echo <&3
stty raw -echo <&4
echo "USV-VCAN-RUN-BOOTED-$NONCE" >/dev/ttyS0

chroot /host /bin/bash /tmp/.vcan-run/cmd.sh </dev/null >&3 2>&4
rc=$?
# stty's tcsetattr(TCSADRAIN) returns once the UARTs have sent everything.
stty raw -echo <&3
stty raw -echo <&4

echo "$rc" >/ctl/rc
sync
echo "USV-VCAN-RUN-END-$NONCE rc=$rc" >/dev/ttyS0
poweroff -f
sleep 10
