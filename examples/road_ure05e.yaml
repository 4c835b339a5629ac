# The URE05e study's road (van Rijk 2010, eq. 3.1): S(n) = c / n^2 with c = 2e-6 m, x = 0:0.05:1234 m.
# Note: Gd(n0) = c * n0^-2 = 2.0e-4 m^3, which is ISO 8608 class C, although the study calls
# it "very smooth". See docs/roads.md.
road:
  kind: psd
  c: 2.0e-6
  w: 2
  length: 1234
  dx: 0.05
  seed: 1
