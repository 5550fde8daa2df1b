"""Geo-referenced legs: A and B on the Earth, the vertical plane of the 2D model along the A -> B track.

The 2D planner flies in a vertical plane: x along the track, h up. :class:`GeoLeg` puts that plane on
the map. A is above *home* (A's ground point, the autopilot's home); B is given by latitude and
longitude (:meth:`GeoLeg.from_points`) or by distance and heading from A (:meth:`GeoLeg.from_heading`).
:meth:`GeoLeg.scenario` yields the 2D :class:`~model.planning.scenario.Scenario` and
:meth:`GeoLeg.locate` maps plan positions (x, h) back to latitude, longitude and altitude.

Altitudes
    Every altitude a leg holds is **above home** (``*_alt_m``), the frame the mission files use
    (MAV_FRAME_GLOBAL_RELATIVE_ALT); ``home_alt_amsl_m`` is home's ground elevation above mean sea
    level, so ``alt_amsl = home_alt_amsl_m + alt``. The constructors take ``alt_ref='amsl'`` for
    altitudes given above mean sea level and convert them once.

The formulas
    Great-circle formulas on a sphere (haversine distance, initial bearing, destination point), with
    geodetic WGS84 latitude and longitude taken as spherical coordinates. The sphere's radius is
    WGS84's radius of curvature at home in the direction of the track (Euler's formula,
    ``1/R = cos^2(az)/M + sin^2(az)/N``), so the sphere osculates the ellipsoid along the leg.
    Against Karney's ellipsoidal geodesics (GeographicLib, used once to measure this, not a
    dependency) at latitudes 0-70 deg and every azimuth, positions along the track and distances
    agree within 8e-7 per km of leg (4 mm at 5 km, 8 cm at 10 km, 2 m at 50 km), azimuths within
    0.001 deg. One sphere of the mean radius for every leg would be off by -0.41 % to +0.56 % in
    distance and by up to 0.19 deg in azimuth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from model.flight.params import finite_float
from model.planning.scenario import Scenario

__all__ = [
    "ALT_REFS",
    "EARTH_MEAN_RADIUS_M",
    "MAX_LEG_M",
    "GeoLeg",
    "wgs84_radius_m",
    "sphere_bearing_deg",
    "true_azimuth_deg",
    "haversine_m",
    "initial_bearing_deg",
    "destination_deg",
    "check_latitude",
    "check_longitude",
]

#: Where the altitudes a user gives are measured from: above home's ground, or above mean sea level.
ALT_REFS = ("home", "amsl")

#: IUGG mean Earth radius R1 [m] (for a plain haversine check; the legs use :func:`wgs84_radius_m`).
EARTH_MEAN_RADIUS_M = 6371008.8

#: The longest leg [m] the formulas are documented for (4e-5 there); longer legs are refused.
MAX_LEG_M = 50_000.0

_WGS84_A_M = 6378137.0
_WGS84_F = 1.0 / 298.257223563
_WGS84_E2 = _WGS84_F * (2.0 - _WGS84_F)


def _wgs84_radii_m(lat_deg: float) -> tuple[float, float]:
    """WGS84's meridional radius M and prime-vertical radius N at ``lat_deg`` [m]."""
    s = math.sin(math.radians(lat_deg))
    w2 = 1.0 - _WGS84_E2 * s * s
    return _WGS84_A_M * (1.0 - _WGS84_E2) / w2**1.5, _WGS84_A_M / math.sqrt(w2)


def sphere_bearing_deg(lat_deg: float, azimuth_deg: float) -> float:
    """The bearing on the latitude-longitude sphere of a true azimuth at ``lat_deg`` [deg].

    A metre north is ``1/M`` rad of latitude, a metre east ``1/(N cos(lat))`` rad of longitude, so the
    azimuth ``az`` points along ``tan(b) = (M/N) tan(az)`` in latitude-longitude.
    """
    m, n = _wgs84_radii_m(lat_deg)
    az = math.radians(azimuth_deg)
    return math.degrees(math.atan2(m * math.sin(az), n * math.cos(az))) % 360.0


def true_azimuth_deg(lat_deg: float, sphere_bearing: float) -> float:
    """The true azimuth [deg] of a bearing on the latitude-longitude sphere (inverse of :func:`sphere_bearing_deg`)."""
    m, n = _wgs84_radii_m(lat_deg)
    b = math.radians(sphere_bearing)
    return math.degrees(math.atan2(n * math.sin(b), m * math.cos(b))) % 360.0


def wgs84_radius_m(lat_deg: float, sphere_bearing: float) -> float:
    """The sphere radius [m] that makes distances exact at ``lat_deg`` along ``sphere_bearing``.

    Along sphere bearing b a central angle d moves ``M d cos(b)`` north and ``N d sin(b)`` east on the
    ellipsoid, so ``R = sqrt((M cos b)^2 + (N sin b)^2)``: 6335.4 km (north-south at the equator) to
    6399.6 km (at the poles).
    """
    m, n = _wgs84_radii_m(lat_deg)
    b = math.radians(sphere_bearing)
    return math.hypot(m * math.cos(b), n * math.sin(b))


def haversine_m(lat1_deg, lon1_deg, lat2_deg, lon2_deg, radius_m: float = EARTH_MEAN_RADIUS_M):
    """Great-circle distance [m] on a sphere of ``radius_m``; arrays broadcast."""
    import numpy as np  # here, not at the top: building the CLI's parser reads ALT_REFS

    p1, p2 = np.radians(lat1_deg), np.radians(lat2_deg)
    dp, dl = p2 - p1, np.radians(np.asarray(lon2_deg, float) - np.asarray(lon1_deg, float))
    a = np.sin(dp / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return 2.0 * radius_m * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def initial_bearing_deg(lat1_deg, lon1_deg, lat2_deg, lon2_deg):
    """Initial great-circle bearing from point 1 to point 2 [deg, clockwise from north, 0-360)."""
    import numpy as np

    p1, p2 = np.radians(lat1_deg), np.radians(lat2_deg)
    dl = np.radians(np.asarray(lon2_deg, float) - np.asarray(lon1_deg, float))
    y = np.sin(dl) * np.cos(p2)
    x = np.cos(p1) * np.sin(p2) - np.sin(p1) * np.cos(p2) * np.cos(dl)
    return np.degrees(np.arctan2(y, x)) % 360.0


def destination_deg(lat_deg: float, lon_deg: float, bearing_deg: float, distance_m, radius_m: float):
    """The point ``distance_m`` along the great circle leaving (lat, lon) at ``bearing_deg``.

    Returns (lat, lon) [deg], arrays shaped like ``distance_m``; negative distances go backwards.
    """
    import numpy as np

    d = np.asarray(distance_m, dtype=float) / radius_m
    p1, l1, b = math.radians(lat_deg), math.radians(lon_deg), math.radians(bearing_deg)
    p2 = np.arcsin(np.sin(p1) * np.cos(d) + np.cos(p1) * np.sin(d) * math.cos(b))
    l2 = l1 + np.arctan2(math.sin(b) * np.sin(d) * math.cos(p1), np.cos(d) - math.sin(p1) * np.sin(p2))
    return np.degrees(p2), (np.degrees(l2) + 540.0) % 360.0 - 180.0


def check_latitude(name: str, lat_deg) -> float:
    """A finite latitude within [-90, 90] deg; a ValueError names ``name`` otherwise."""
    v = finite_float(name, lat_deg)
    if not -90.0 <= v <= 90.0:
        raise ValueError(f"{name}: latitude must lie within [-90, 90] deg, got {v:g}")
    return v


def check_longitude(name: str, lon_deg) -> float:
    """A finite longitude within [-180, 180] deg; a ValueError names ``name`` otherwise."""
    v = finite_float(name, lon_deg)
    if not -180.0 <= v <= 180.0:
        raise ValueError(f"{name}: longitude must lie within [-180, 180] deg, got {v:g}")
    return v


def _check_alt_ref(alt_ref: str) -> str:
    if alt_ref not in ALT_REFS:
        raise ValueError(f"alt_ref: expected one of {', '.join(ALT_REFS)}, got {alt_ref!r}")
    return alt_ref


@dataclass(frozen=True)
class GeoLeg:
    """A leg from A (above home) to B, on the Earth.

    Build it with :meth:`from_points` or :meth:`from_heading` (they validate); the plain constructor
    takes the fields as they are.

    Attributes
    ----------
    home_lat_deg, home_lon_deg : float
        Home, A's ground point [deg, WGS84].
    home_alt_amsl_m : float
        Home's ground elevation above mean sea level [m].
    start_alt_m : float
        A's altitude above home [m].
    goal_lat_deg, goal_lon_deg : float
        B [deg, WGS84].
    goal_alt_m : float
        B's altitude above home [m].
    """

    home_lat_deg: float
    home_lon_deg: float
    home_alt_amsl_m: float
    start_alt_m: float
    goal_lat_deg: float
    goal_lon_deg: float
    goal_alt_m: float

    # ---------------------------------------------------------------------------------- builders

    @classmethod
    def from_points(cls, home_lat_deg: float, home_lon_deg: float, goal_lat_deg: float, goal_lon_deg: float,
                    start_alt_m: float, goal_alt_m: float, home_alt_amsl_m: float = 0.0,
                    alt_ref: str = "home") -> "GeoLeg":
        """A leg to B given by latitude and longitude.

        Parameters
        ----------
        home_lat_deg, home_lon_deg : home (A's ground point) [deg]
        goal_lat_deg, goal_lon_deg : B [deg]
        start_alt_m, goal_alt_m : A's and B's altitudes [m], above home or above mean sea level as
            ``alt_ref`` says
        home_alt_amsl_m : home's ground elevation above mean sea level [m]
        alt_ref : {'home', 'amsl'}
        """
        lat0, lon0 = check_latitude("home latitude", home_lat_deg), check_longitude("home longitude", home_lon_deg)
        lat1, lon1 = check_latitude("goal latitude", goal_lat_deg), check_longitude("goal longitude", goal_lon_deg)
        z0 = finite_float("home altitude", home_alt_amsl_m)
        off = z0 if _check_alt_ref(alt_ref) == "amsl" else 0.0
        leg = cls(lat0, lon0, z0, finite_float("start altitude", start_alt_m) - off, lat1, lon1,
                  finite_float("goal altitude", goal_alt_m) - off)
        leg._check_length()
        return leg

    @classmethod
    def from_heading(cls, home_lat_deg: float, home_lon_deg: float, heading_deg: float, distance_m: float,
                     start_alt_m: float, goal_alt_m: float, home_alt_amsl_m: float = 0.0,
                     alt_ref: str = "home") -> "GeoLeg":
        """A leg to B ``distance_m`` from home along ``heading_deg`` (true, clockwise from north).

        A negative distance puts B behind home (the heading turned round). Other parameters as
        :meth:`from_points`.
        """
        lat0, lon0 = check_latitude("home latitude", home_lat_deg), check_longitude("home longitude", home_lon_deg)
        hdg = finite_float("heading", heading_deg)
        d = finite_float("distance", distance_m)
        if d < 0:
            hdg, d = hdg + 180.0, -d
        if abs(abs(lat0) - 90.0) < 1e-9:
            raise ValueError(f"home latitude: {lat0:g} is a pole, where a heading has no meaning")
        if not 0.0 < d <= MAX_LEG_M:
            raise ValueError(f"distance: the leg must be longer than 0 and at most {MAX_LEG_M / 1e3:g} km, got {d:g} m")
        b = sphere_bearing_deg(lat0, hdg)
        lat1, lon1 = destination_deg(lat0, lon0, b, d, wgs84_radius_m(lat0, b))
        z0 = finite_float("home altitude", home_alt_amsl_m)
        off = z0 if _check_alt_ref(alt_ref) == "amsl" else 0.0
        return cls(lat0, lon0, z0, finite_float("start altitude", start_alt_m) - off, float(lat1), float(lon1),
                   finite_float("goal altitude", goal_alt_m) - off)

    def _check_length(self) -> None:
        d = self.distance_m
        if not d > 0.0:
            raise ValueError("goal: B is at home; the leg needs B somewhere else")
        if d > MAX_LEG_M * (1.0 + 1e-9):
            raise ValueError(f"goal: the leg is {d / 1e3:.1f} km long; the geo-referencing is documented up to "
                             f"{MAX_LEG_M / 1e3:g} km")
        if abs(abs(self.home_lat_deg) - 90.0) < 1e-9:
            raise ValueError(f"home latitude: {self.home_lat_deg:g} is a pole, where the track has no bearing")

    # ---------------------------------------------------------------------------------- geometry

    @property
    def sphere_bearing_deg(self) -> float:
        """The track's initial great-circle bearing at home on the latitude-longitude sphere [deg, 0-360)."""
        return float(initial_bearing_deg(self.home_lat_deg, self.home_lon_deg, self.goal_lat_deg, self.goal_lon_deg))

    @property
    def bearing_deg(self) -> float:
        """The track's true azimuth at home [deg, clockwise from true north, 0-360): the heading to fly."""
        return true_azimuth_deg(self.home_lat_deg, self.sphere_bearing_deg)

    @property
    def radius_m(self) -> float:
        """The sphere's radius [m] for this leg (:func:`wgs84_radius_m` at home along the track)."""
        return wgs84_radius_m(self.home_lat_deg, self.sphere_bearing_deg)

    @property
    def distance_m(self) -> float:
        """Ground distance from home to B along the track [m]."""
        return float(haversine_m(self.home_lat_deg, self.home_lon_deg, self.goal_lat_deg, self.goal_lon_deg,
                                 self.radius_m))

    @property
    def start_alt_amsl_m(self) -> float:
        return self.home_alt_amsl_m + self.start_alt_m

    @property
    def goal_alt_amsl_m(self) -> float:
        return self.home_alt_amsl_m + self.goal_alt_m

    def scenario(self, base: Scenario | None = None) -> Scenario:
        """The 2D question: A = (0, start altitude), B = (distance, goal altitude), altitudes above home.

        The other fields (airspeed, power model, grid, ...) come from ``base`` (default :class:`Scenario`).
        """
        base = Scenario() if base is None else base
        # to the micrometre: the lat/lon round trip of from_heading leaves ~1e-9 m of noise
        return replace(base, start_m=(0.0, float(self.start_alt_m)),
                       goal_m=(round(self.distance_m, 6), float(self.goal_alt_m)))

    def locate(self, x_m, h_m=None):
        """Plan positions on the map.

        Parameters
        ----------
        x_m : array_like, shape (n,)
            Distance along the track from home [m] (the plan's x; negative is behind home).
        h_m : array_like, shape (n,), optional
            Altitude above home [m] (the plan's h).

        Returns
        -------
        lat_deg, lon_deg : ndarray, shape (n,)
        alt_m : ndarray, shape (n,)
            Altitude above home [m] (add ``home_alt_amsl_m`` for above mean sea level); only when
            ``h_m`` is given.
        """
        lat, lon = destination_deg(self.home_lat_deg, self.home_lon_deg, self.sphere_bearing_deg, x_m, self.radius_m)
        if h_m is None:
            return lat, lon
        import numpy as np

        return lat, lon, np.broadcast_arrays(np.asarray(h_m, dtype=float), lat)[0].copy()

    def describe(self) -> str:
        """One line for people: both ends, the distance, the bearing, the altitude reference."""
        return (f"A {_latlon(self.home_lat_deg, self.home_lon_deg)}, {self.start_alt_m:.1f} m above home "
                f"(home ground {self.home_alt_amsl_m:.1f} m AMSL) -> B {_latlon(self.goal_lat_deg, self.goal_lon_deg)}, "
                f"{self.goal_alt_m:.1f} m above home; {self.distance_m:.1f} m at bearing {self.bearing_deg:.2f} deg")

    def to_dict(self) -> dict[str, float]:
        return {"home_lat_deg": self.home_lat_deg, "home_lon_deg": self.home_lon_deg,
                "home_alt_amsl_m": self.home_alt_amsl_m, "start_alt_m": self.start_alt_m,
                "goal_lat_deg": self.goal_lat_deg, "goal_lon_deg": self.goal_lon_deg, "goal_alt_m": self.goal_alt_m,
                "distance_m": self.distance_m, "bearing_deg": self.bearing_deg}


def _latlon(lat: float, lon: float) -> str:
    return f"{abs(lat):.6f} {'N' if lat >= 0 else 'S'} {abs(lon):.6f} {'E' if lon >= 0 else 'W'}"
