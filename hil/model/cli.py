"""``hil design EXPERIMENT --out DIR``: the chapter 6 experiments with the design model."""
from __future__ import annotations

import click

from hil.model.experiments import EXPERIMENTS


@click.command()
@click.argument("experiment", type=click.Choice(EXPERIMENTS + ("all",)))
@click.option("--out", type=click.Path(file_okay=False), required=True, help="Directory for the PNG and JSON files.")
def design(experiment, out):
    """Reproduce a chapter 6 simulation figure (or all): a plot and a JSON of its figures of merit.

    \b
    fig6.3  high-gain observer (epsilon = 10, epsilon_h = 20)
    fig6.4  output-feedback ground-track controller (a = 0.25, k1 = 0.18, k2 = 0.7)
    fig6.5  proportional ground-track heading hold, 15 deg step
    fig6.6  the same, normalised responses to 15-135 deg steps, P = 1.5 (the firmware's)
    fig6.7  the same with P = 0.25
    fig6.8  altitude hold, a step in the desired altitude, wings level
    fig6.9  altitude hold while banking phi(t) = 45 deg sin t
    all     every one of them

    Each writes EXPERIMENT.png and EXPERIMENT.json into --out (docs/design.md).
    """
    from hil.model.experiments import run_experiment, write_experiment
    names = EXPERIMENTS if experiment == "all" else (experiment,)
    for name in names:
        result = run_experiment(name)
        for path in write_experiment(result, out):
            click.echo(str(path))
