"""The legacy output files (``docs/file-formats.md`` section 7).

* :mod:`.catalogue` -- every file's columns, units and Fortran format;
* :mod:`.schedule` -- which files a run opens and which write event gives each a row;
* :mod:`.writers` -- the streaming time-history writers and the field-file writers.

The names below are the public interface of the three modules.
"""
from .catalogue import (FIELD_FILES, LEGACY_FILES, TIME_HISTORY_ORDER, V51_FILES, Column,
                        FileSpec, TIMESTEP_FILE, cestatii_spec, file_spec, vector_spec)
from .schedule import EVENTS, OutputOptions, files_for_options, writes_at
from .writers import (OutputSet, TimeHistoryWriter, write_disk_mesh, write_disktop, write_field,
                      write_final_fields, write_floor_samples, write_pressure_field, write_topog)

__all__ = [
    "Column", "FileSpec", "OutputOptions", "TimeHistoryWriter", "OutputSet",
    "LEGACY_FILES", "V51_FILES", "TIMESTEP_FILE", "TIME_HISTORY_ORDER", "FIELD_FILES",
    "file_spec", "cestatii_spec", "vector_spec", "files_for_options", "EVENTS", "writes_at",
    "write_field", "write_topog", "write_pressure_field",
    "write_final_fields", "write_disktop", "write_floor_samples", "write_disk_mesh",
]
