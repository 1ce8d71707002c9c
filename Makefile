# `make test` is the one test command: README, developers and CI run the same script.
.PHONY: test bench demo
test:
	./scripts/test.sh
bench:
	cargo bench -p dualarm-benches
demo:
	./.venv/bin/dualarm demo --out docs
