# gantry-tau codegen. `make demo` and `make test` set up everything they need (.venv).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CC     ?= gcc
CFLAGS_STRICT := -std=c99 -Wall -Wextra -Werror -Wpedantic -Wshadow -O2

.PHONY: venv demo test regenerate check-generated lib example clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

## the main job: IK, Jacobian and FK of the seed's test poses and home pose
demo: $(STAMP)
	$(BIN)/gantrytau demo

## the tests (pytest), including the golden check of generated/
test: $(STAMP)
	$(BIN)/pytest -q

## re-derive and re-emit generated/ after a geometry change
regenerate: $(STAMP)
	$(BIN)/gantrytau regenerate

## regenerate into a temporary folder and diff against the checked-in tree
check-generated: $(STAMP)
	@tmp=$$(mktemp -d) && $(BIN)/gantrytau regenerate --output $$tmp > /dev/null && \
	  diff -ru generated $$tmp -x __pycache__ && rm -rf $$tmp && echo "generated/ is up to date"

## static library + header for a real-time target, and the example program that uses it
lib: build/lib/libgantrytau.a

build/lib/libgantrytau.a: generated/c/gantrytau.c generated/c/gantrytau.h
	mkdir -p build/lib
	$(CC) $(CFLAGS_STRICT) -c generated/c/gantrytau.c -o build/lib/gantrytau.o
	ar rcs $@ build/lib/gantrytau.o
	cp generated/c/gantrytau.h build/lib/

example: build/lib/libgantrytau.a examples/ik_example.c
	$(CC) $(CFLAGS_STRICT) -Ibuild/lib examples/ik_example.c build/lib/libgantrytau.a -lm -o build/ik_example
	./build/ik_example

clean:
	rm -rf build
