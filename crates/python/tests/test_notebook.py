"""docs/notebooks/magbear.ipynb executed with nbclient (a failing cell or assertion fails)."""

from conftest import ROOT, require

NOTEBOOK = ROOT / "docs/notebooks/magbear.ipynb"


def test_the_magbear_notebook_runs():
    try:
        import nbclient
        import nbformat
    except ImportError:
        require("nbclient and nbformat (pip install nbclient nbformat ipykernel)")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOK.parent)}}
    )
    client.execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "relative degrees: [3, 3, 3, 3, 3]" in text
    assert text.count("\n") > 10
    images = [o for c in nb.cells for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert images, "the plot cell shows a figure"
