# The seed moheta: u2
hofa:
  z1:([x]
  z2# T: