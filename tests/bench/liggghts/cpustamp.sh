#!/bin/sh
# cpustamp.sh FILE TAG -- append "TAG TICKS HZ" to FILE, TICKS being the CPU
# time (user + system, in clock ticks) of every LIGGGHTS rank so far.  Run
# from LIGGGHTS's `shell` command on rank 0: it walks up to its liggghts
# ancestor and sums that process and its sibling ranks (same parent, same
# name), so that mpirun -np 2 counts both ranks.
f=$1 tag=$2
p=$$
while [ "$p" -gt 1 ]; do
	comm=$(cat /proc/$p/comm 2>/dev/null) || exit 1
	[ "$comm" = liggghts ] && break
	p=$(sed 's/.*) //' /proc/$p/stat | awk '{print $2}')
done
[ "$comm" = liggghts ] || { echo "cpustamp: no liggghts ancestor" >&2; exit 1; }
parent=$(sed 's/.*) //' /proc/$p/stat | awk '{print $2}')
t=0
for s in /proc/[0-9]*/stat; do
	d=${s%/stat}
	[ "$(cat $d/comm 2>/dev/null)" = liggghts ] || continue
	v=$(sed 's/.*) //' $s 2>/dev/null | awk -v P="$parent" '$2 == P {print $12 + $13}')
	[ -n "$v" ] && t=$((t + v))
done
echo "$tag $t $(getconf CLK_TCK)" >> "$f"
