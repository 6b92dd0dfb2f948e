"""Write a path program's moves as a C header, for bench/bench_path.c (make bench)."""
import sys

from gantrytau.path.program import load_path_program


def main(source: str, target: str) -> None:
    program = load_path_program(source)
    rows = ",\n".join("    { " + ", ".join(repr(float(v)) for v in move) + " }" for move in program.moves)
    with open(target, "w", encoding="utf-8") as handle:
        handle.write(f"/* the moves of {program.name}, written by bench/emit_path_moves.py */\n")
        handle.write(f"#define BENCH_N_MOVES {len(program.moves)}\n#define BENCH_LOOPS {program.loops}\n")
        handle.write(f"static const double bench_moves[BENCH_N_MOVES][7] = {{\n{rows}\n}};\n")


if __name__ == "__main__":
    main(*sys.argv[1:])
