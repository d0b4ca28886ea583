# solid_fraction.awk -- solid fraction of a LIGGGHTS `custom id x y z radius`
# dump in the band 4R..12R above the bottom wall (z = 0): the volume of the
# spheres whose centres lie in the band over the band's volume X*Y*8R.
# Measured the same way as our side's solid_fraction.
# Usage: awk -v X=.. -v Y=.. -v R=.. -f solid_fraction.awk DUMP
/^ITEM: ATOMS/ { for (i = 3; i <= NF; i++) col[$i] = i - 2; atoms = 1; next }
/^ITEM:/ { atoms = 0; next }
atoms {
	z = $col["z"]; r = $col["radius"]
	if (z >= 4 * R && z < 12 * R) v += 4.0 / 3.0 * 3.141592653589793 * r * r * r
	n++
}
END {
	if (n == 0) { print "solid_fraction.awk: no atoms in " FILENAME > "/dev/stderr"; exit 1 }
	printf "%.4f %d\n", v / (X * Y * 8 * R), n
}
