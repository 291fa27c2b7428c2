"""The run's plots when the plot worker fails: by the kind of its failure, not by the
text of its message (hil/runner.py, _plots)."""
from hil.config import loads_config
from hil.report.plot_worker import PlotFailed, PlotWorkerGone
from hil.runner import _plots, run_bench


class Failing:
    def __init__(self, exc):
        self.exc = exc

    def result(self):
        raise self.exc


def test_a_worker_gone_is_drawn_in_process_and_a_refusal_is_reported(tmp_path, capsys):
    run_dir = tmp_path / "run"
    run_bench(loads_config("", "<test>", ["scenario.duration_s=3", "output.plots=false"]), run_dir)
    # The message says nothing of the kind: only the type decides.
    drawn = _plots(Failing(PlotWorkerGone("status 9")), run_dir)
    assert sorted(p.name for p in drawn) == ["fig7_4.png", "ground_track.png"]
    assert all(p.is_file() for p in drawn)
    assert _plots(Failing(PlotFailed("without an answer")), run_dir) == []
    assert capsys.readouterr().err == "hil: no plots: without an answer\n"
