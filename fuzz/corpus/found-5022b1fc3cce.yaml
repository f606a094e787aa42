# The seed model in an aggressive scenario (READak pitcﬂﬂﬂ 0.7 rad.nt): x_re
name: pl