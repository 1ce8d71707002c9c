# `make test` is the one test command: README, developers and CI run the same script.
.PHONY: test check bench demo docs
test:
	./scripts/test.sh
# The edit loop: the tests of what changed, the package built into .venv by maturin develop.
check:
	./scripts/check.sh
bench:
	cargo bench -p dualarm-benches
demo:
	./.venv/bin/dualarm demo --out docs
# Regenerates every result and figure the README and docs/ show (about 2 minutes on 2 cores); the
# user's commands never write into the tree, this target does, on purpose.
DUALARM = ./.venv/bin/dualarm
docs:
	$(DUALARM) reproduce --out docs/reproduce --force
	$(DUALARM) compare --out docs/compare --force
	$(DUALARM) faults --out docs/faults --force
	$(DUALARM) faults --combinations --out docs/faults-combinations --force
	$(DUALARM) faults --controllers cmc-wrist --out docs/faults-wrist --force
	$(DUALARM) run single-arm-circle --out docs/single-arm-circle --force
	./.venv/bin/python scripts/stick_slip.py --out docs/figures
	./.venv/bin/python scripts/engines_fig7.py --out docs/figures --force
	./.venv/bin/python scripts/contact_figure.py --out docs/figures --force
	$(DUALARM) keys --markdown > docs/scenario-reference.md
	$(DUALARM) animate docs/reproduce/cmc --out docs/figures/paper-cmc.gif --fps 6 --dpi 60 --force
