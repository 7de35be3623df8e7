#!/bin/sh
# Kheperax 0.2.0's default task and `neurogen bench --only maze`, side by side on one core
# (docs/performance.md): ROUNDS rounds (default 2), the order swapped each round, each program
# pinned to core $CORE (default 1). Prints each round's robot-steps per second and their ratio.
#
#   KHEPERAX_PYTHON  the Python of Kheperax's virtual environment
#                    (default ~/.cache/kheperax-venv/bin/python)
#   NEUROGEN         the neurogen binary (default target/release/neurogen)
set -eu
rounds=${1:-2}
core=${CORE:-1}
python=${KHEPERAX_PYTHON:-$HOME/.cache/kheperax-venv/bin/python}
neurogen=${NEUROGEN:-target/release/neurogen}
here=$(dirname "$0")

kheperax() {
    taskset -c "$core" "$python" "$here/kheperax-bench.py" --episode-length 1000 --evaluations 0 \
        | sed -n 's/.*steps\/s (best) = \([0-9,]*\).*/\1/p' | tr -d , \
        | awk '{ printf "%.3f", $1 / 1e6 }'
}

ours() {
    taskset -c "$core" "$neurogen" bench --only maze --seconds 1 --repeats 3 \
        | sed -n 's/^maze: *\([0-9.]*\) M.*/\1/p'
}

echo "round  Kheperax (M robot-steps/s)  neurogen (M robot-steps/s)  ratio"
for round in $(seq "$rounds"); do
    if [ $((round % 2)) -eq 1 ]; then
        k=$(kheperax)
        n=$(ours)
    else
        n=$(ours)
        k=$(kheperax)
    fi
    if [ -z "$k" ] || [ -z "$n" ]; then
        echo "round $round: a figure is missing (Kheperax: '$k', neurogen: '$n')" >&2
        exit 1
    fi
    awk -v r="$round" -v k="$k" -v n="$n" 'BEGIN { printf "%5d  %26.3f  %26.3f  %5.1f\n", r, k, n, n / k }'
done
