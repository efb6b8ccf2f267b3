"""One module per configuration table ``configuration.<section>``, each naming its ``SETTINGS`` class.

The settings classes (:class:`~surromiss.disciplines.settings.Settings`) are declared beside the
discipline that reads them (``disciplines/fqa.py``, ``disciplines/geom/settings.py``, ...) or, for
the sections read by the commands (``doe``, ``optimization``, ``surrogates``), here; the schema
of each table is generated from them (:func:`surromiss.mission.schema.settings_classes`).
"""
