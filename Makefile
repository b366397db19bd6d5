# The two commands a newcomer needs: `make demo` and `make test`.
# Both bootstrap the machine first (see scripts/bootstrap.sh).
.PHONY: demo test test-slow bench bench-speech bench-speech-enrolled tune-speech bootstrap clean

VENV := .venv
BTUF := $(VENV)/bin/btuf

bootstrap:
	@scripts/bootstrap.sh

demo: bootstrap
	$(BTUF) demo

# pytest (all but the slow fuzz runs), then the wheel installed outside the checkout runs parse, check and the
# demo (scripts/check_wheel.sh). `make test-slow` runs the slow ones: 10,000 fuzz lines, 100 hostile WAVs.
test: bootstrap
	$(VENV)/bin/python -m pytest -m "not slow"
	PYTHON=$(VENV)/bin/python scripts/check_wheel.sh

test-slow: bootstrap
	$(VENV)/bin/python -m pytest -m slow

bench: bootstrap
	$(VENV)/bin/python tests/benchmarks/bench_core.py
	$(VENV)/bin/python tests/benchmarks/bench_skills.py
	$(VENV)/bin/python tests/benchmarks/bench_dialogue.py
	$(VENV)/bin/python tests/benchmarks/bench_parse_bounds.py

bench-speech: bootstrap
	$(VENV)/bin/python tests/benchmarks/bench_speech.py
	$(VENV)/bin/python tests/benchmarks/bench_speech_engines.py --half reported --engines whisper,pocketsphinx

bench-speech-enrolled: bootstrap
	$(VENV)/bin/python tests/benchmarks/bench_speech.py --enrol

tune-speech: bootstrap
	$(VENV)/bin/python tests/benchmarks/tune_speech_rejection.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
