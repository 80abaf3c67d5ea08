# Convenience targets; ./run is the entry point (it needs no make).
.PHONY: setup figures test bench
setup: ; ./run setup
figures: ; ./run figures
test: ; ./run test
bench: ; ./run bench
