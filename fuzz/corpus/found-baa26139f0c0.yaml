# The seed model in an aggressive scenario (README, seedname: refs
order experiment): x_ref = 2 sin 2t with
# transfer 1, so tlawloop follows t: 1
coo