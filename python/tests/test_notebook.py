"""examples/quickstart.ipynb runs top to bottom (nbclient; about 10 s on 2 cores), and is
stored with its outputs (so it reads on a repository browser) from a run of the same cells."""

import nbformat
from nbclient import NotebookClient

NOTEBOOK = "examples/quickstart.ipynb"


def _errors(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]


def test_quickstart_notebook_runs(root, tmp_path):
    nb = nbformat.read(root / NOTEBOOK, as_version=4)
    # From a folder that is not the repository: the models ship inside the package.
    client = NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    assert not _errors(nb)
    assert any(o.get("output_type") == "display_data" for c in nb.cells for o in c.get("outputs", [])), "no figure"


def test_quickstart_notebook_is_stored_with_its_outputs(root):
    nb = nbformat.read(root / NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    counts = [c.execution_count for c in code]
    assert counts == list(range(1, len(code) + 1)), f"re-execute it top to bottom before committing: {counts}"
    assert all(c.outputs for c in code), "a code cell without outputs"
    assert not _errors(nb)
    figures = sum("image/png" in o.get("data", {}) for c in code for o in c.outputs)
    assert figures >= 4, f"{figures} figures stored"
    streams = [o for c in code for o in c.outputs if o.output_type == "stream"]
    assert not any("\r" in o.text for o in streams), "progress lines stored in the notebook"
