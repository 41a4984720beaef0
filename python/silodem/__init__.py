"""silodem: read the results of the silodem DEM engine in Python, draw the paper's figures, fit them.

    import silodem
    run = silodem.load_run("runs/quick")            # .fields (xarray), .tables (pandas), .summary, .config
    study = silodem.load_study("runs/quick-study")  # .cases: D, H, N, .merged (a Run), .member_summaries
    mu = silodem.load_sweep("runs/friction-sweep", "contact.mu_p")  # xarray, the swept key a dimension

`python3 -m silodem.figures DIR` draws the figures of a study folder (DIR/figures/), `silodem.fits` fits
the 2-D Beverloo law and the outlet velocity profile. Errors: silodem.errors (SilodemDataError and its
subclasses MissingFileError, CorruptFileError, UnknownFormatError). Runs on Debian's python3 packages
(numpy, pandas, xarray, h5py; matplotlib and scipy for figures and fits).
"""

from .errors import CorruptFileError, MissingFileError, SilodemDataError, UnknownFormatError
from .data import Case, Run, Study, load_run, load_study, read_csv, read_fields_h5, read_json
from .sweeps import load_sweep, load_sweeps, sweep_keys

__version__ = "0.1.0"

__all__ = [
    "Case", "CorruptFileError", "MissingFileError", "Run", "SilodemDataError", "Study", "UnknownFormatError",
    "load_run", "load_study", "load_sweep", "load_sweeps", "read_csv", "read_fields_h5", "read_json", "sweep_keys",
    "__version__",
]
