"""Reference cases of the seed paper and the case files of the ``omffd`` command.

- :mod:`omffd.cases.airfoil`: the Section III verification case (``omffd demo airfoil``);
- :mod:`omffd.cases.deform_case`: :class:`DeformCase`, the ``omffd deform`` case runner;
- :mod:`omffd.cases.deform_schema`: its declared keys (:data:`SCHEMA`) and cross-key rules;
- :mod:`omffd.cases.deform_space`: the space and manipulation a case builds;
- :mod:`omffd.cases.deform_inputs`, :mod:`omffd.cases.deform_faces`: the files a case names,
  and the lattice faces its mesh crosses;
- :mod:`omffd.cases.deform_output`: where a case writes its mesh, checked before any work;
- :mod:`omffd.cases.case_schema`, :mod:`omffd.cases.case_type`,
  :mod:`omffd.cases.case_composite`: the schema machinery (:class:`CaseSchema`,
  :class:`CaseType`, the scalar and the composite value types);
- :mod:`omffd.cases.case_mesh`: :class:`CaseMesh`, a mesh file read, measured and written;
- :mod:`omffd.cases.case_source`: SU2 and CGNS inputs written back in their own format;
- :mod:`omffd.cases.wing_study`: :class:`WingStudy`, the Section V hierarchical wing drag
  minimization (``omffd wing``), with its :class:`WingBudget`, :class:`WingEvaluator`,
  :class:`WingStudyResult`, gradient-based reference (:class:`ReferenceDriver`), report
  (:func:`write_report`, :func:`table_rows`, :func:`table_markdown`), figures
  (:func:`history_figure`, :func:`planform_figure`) and planform measures
  (:func:`planform_metrics`, :func:`edge_curvature`), and the adaptive fine level's choice
  (:class:`AdaptivePilots`).

Every public name is importable from here; modules are imported on first use.
"""

from omffd._lazy import lazy_namespace

_MODULES = {
    "omffd.cases.airfoil": ("AirfoilCaseResult", "rigid_deviation", "section3_airfoil"),
    "omffd.cases.case_mesh": ("CaseMesh", "is_plot3d"),
    "omffd.cases.case_source": ("lost_text", "read_source", "source_format"),
    "omffd.cases.case_schema": ("REQUIRED", "CaseSchema", "Derived"),
    "omffd.cases.case_type": ("CaseType", "boolean", "choice", "filename", "integer_type",
                              "is_number", "number", "render"),
    "omffd.cases.case_composite": ("faces", "index_list", "one_of", "points",
                                   "symmetry_planes", "vector"),
    "omffd.cases.deform_case": ("DeformCase",),
    "omffd.cases.deform_schema": ("SCHEMA", "check_rules", "check_space"),
    "omffd.cases.deform_space": ("build_manipulation", "build_space", "solve"),
    "omffd.cases.deform_output": ("check_output", "input_files", "output_path"),
    "omffd.cases.deform_inputs": ("existing_file", "read_centres", "resolve_space", "where"),
    "omffd.cases.deform_faces": ("FACE_NAMES", "box_params", "crossed_faces",
                                 "crossing_warning", "open_faces"),
    "omffd.cases.wing_adaptive": ("AdaptivePilots",),
    "omffd.cases.wing_budget": ("COARSE_OPTIONS", "FINE_OPTIONS", "WingBudget"),
    "omffd.cases.wing_evaluator": ("WingEvaluator",),
    "omffd.cases.wing_figures": ("history_figure", "planform_figure"),
    "omffd.cases.wing_reference": ("ReferenceDriver", "reference_outcome", "run_reference"),
    "omffd.cases.wing_report": ("table_markdown", "table_rows", "write_report"),
    "omffd.cases.wing_planform": ("edge_curvature", "planform_markdown", "planform_metrics",
                                  "plot_distributions"),
    "omffd.cases.wing_study": ("WingStudy",),
    "omffd.cases.wing_study_result": ("WingStudyResult",),
}
_LAZY = {name: module for module, names in _MODULES.items() for name in names}

__all__, __getattr__, __dir__ = lazy_namespace(
    __name__, _LAZY, submodules=[m.rsplit(".", 1)[1] for m in _MODULES])
