"""Flight logs in, segments, coefficient fitting (``identify``), synthetic logs (``synth``), the calibrated preset (``calibration``)."""
