"""Analysis of saved runs: statistics over seeds and behaviour labels. Never imports an algorithm."""
