"""dynrough -- dynamic road roughness from measured road profiles.

The pipeline, one module a step:

road      :mod:`dynrough.io` (measured profiles), :mod:`dynrough.spectrum`
          (PSD, two-slope fit, ISO 8608 grade, synthesis)
vehicle   :mod:`dynrough.vehicle` (quarter car, FRFs, response spectra,
          time-domain response), :mod:`dynrough.iri`
pavement  :mod:`dynrough.pavement` (beam on a Kelvin foundation, moving load)
roughness :mod:`dynrough.roughness` (z_d = z0 + z_r, one-way and two-way),
          :mod:`dynrough.stats`
surveys   :mod:`dynrough.survey` (network batches on Dask, Parquet tables),
          :mod:`dynrough.inertial` (raw inertial-profiler channels to profiles)

All quantities are SI; PSD conventions are those of ``docs/physics.md`` §1.
"""
from . import _core
from ._core import DynroughError, DynroughWarning
from ._warnings import CriticalSpeedWarning, LiftOffWarning, TransientWarning
from ._limits import Limits, WorkLimitError, get_limits, limits, set_limits
from . import datasets, plot
from .io import read_profile, read_profiles, write_profile
from .profile import Profile

__version__ = _core.__version__

from .spectrum import (ISO8608, Bands, ISOGrade, PSDFit, Spectrum, TabulatedPSD, TwoSlope,
                       WelchState, fit_psd, iso8608_class, psd, synthesize)
from .vehicle import (Discretisation, Modes, QuarterCar, ResponsePSD, ResponseRMS, Simulation,
                      SimulationStream)
from .iri import IRICumulative, IRIStream, IRITable, iri, iri_batch, iri_cumulative, mri
from .pavement import Pavement, SpanModes
from . import roughness, stats
from .roughness import DynamicRoughness, RoughnessPSD, RoughnessSummary, dynamic_roughness
from .stats import (EnsembleStatistics, PiecewisePSD, Stationarity, ensemble_statistics,
                    piecewise_psd)
from . import inertial
from .inertial import (Agreement, InertialProfiles, InertialRecord, InertialStream,
                       inertial_profile, profile_agreement, read_inertial, simulate_rig)
from . import survey   # dr.survey.run(...): dask and pyarrow are imported only when used


def fftw_version():
    """Version string of the FFTW library dynrough is linked against."""
    return _core._fftw_version()
