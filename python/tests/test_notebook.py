"""examples/quickstart.ipynb runs top to bottom (nbclient; about 10 s on 2 cores) and is
stored without outputs."""

import nbformat
from nbclient import NotebookClient

NOTEBOOK = "examples/quickstart.ipynb"


def test_quickstart_notebook_runs(root):
    nb = nbformat.read(root / NOTEBOOK, as_version=4)
    client = NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(root / "examples")}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    assert any(o.get("output_type") == "display_data" for c in nb.cells for o in c.get("outputs", [])), "no figure"


def test_quickstart_notebook_is_stored_without_outputs(root):
    nb = nbformat.read(root / NOTEBOOK, as_version=4)
    for c in nb.cells:
        if c.cell_type == "code":
            assert c.outputs == [] and c.execution_count is None, "strip the outputs before committing"
