"""Learning: tabular Q(lambda), the greedy policy, retiming to the 4 s routine and the run files."""
