# an error file with nothing but a seed: every tolerance 0
seed: 3
