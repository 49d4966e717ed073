"""Know your wall: the contact identified from a log (arrays, CSV, a DataFrame, a ROS 2 bag).

* :class:`ContactLog`: time, the measured pressing force, the tool's position (and its
  velocity, the commanded position) along the force axis, checked; read from arrays,
  a CSV, a pandas DataFrame or a ROS 2 bag (``geometry_msgs/msg/WrenchStamped`` with
  a pose topic or ``sensor_msgs/msg/JointState`` and a robot model, through the
  pure-Python ``rosbags``), and written to one (:func:`write_bag`);
* :func:`identify` (:func:`identify_contact` on arrays): contact onset and loss
  (:func:`detect_contact`), the surface, a Kelvin–Voigt and a Hunt–Crossley contact
  fitted in batch (:func:`fit_kelvin_voigt`, :func:`fit_hunt_crossley`) with
  confidence intervals, the model the data support, and
  :meth:`ContactEstimate.ke_range` for a design; :class:`RecursiveLeastSquares` for
  online fits;
* :func:`fit_sensor`: the sensor's first-order cut-off and delay in ticks, fitted
  through the contact model to the logged transients (:func:`identify` does it by
  default), and :meth:`ContactEstimate.sensor` / :meth:`ContactEstimate.design_inputs`
  for :meth:`fti_analysis.design.ForceLoop.design` and
  :func:`fti_analysis.analysis.pose_force_loop`;
* :func:`effective_mass` (:func:`fit_effective_mass` on arrays): the robot's effective
  mass along the axis, m_r ẍ = u - f + c, where the log carries the actuation force
  ``u`` (positions and forces alone do not determine it).
"""

from ._contact import (
    MODEL_CONFIDENCE,
    ContactEstimate,
    ContactSegment,
    HuntCrossleyFit,
    KelvinVoigtFit,
    RecursiveLeastSquares,
    detect_contact,
    fit_hunt_crossley,
    fit_kelvin_voigt,
    identify,
    identify_contact,
    noise_std,
)
from ._log import COLUMNS, MIN_SAMPLES, ContactLog, write_bag
from ._mass import MassFit, effective_mass, fit_effective_mass
from ._sensor import MAX_FIT_DELAY, UPSAMPLE, SensorFit, fit_sensor

__all__ = [
    "ContactLog",
    "write_bag",
    "identify",
    "identify_contact",
    "ContactEstimate",
    "ContactSegment",
    "detect_contact",
    "KelvinVoigtFit",
    "HuntCrossleyFit",
    "fit_kelvin_voigt",
    "fit_hunt_crossley",
    "RecursiveLeastSquares",
    "noise_std",
    "MODEL_CONFIDENCE",
    "SensorFit",
    "MassFit",
    "fit_effective_mass",
    "effective_mass",
    "fit_sensor",
    "MAX_FIT_DELAY",
    "UPSAMPLE",
    "COLUMNS",
    "MIN_SAMPLES",
]
