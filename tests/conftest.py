"""Suite-wide markers: what `make test-fast` leaves out.

The gallery (every example through the kernel), the arris reader and the headless browser are the
slow, whole-product tests; they carry the ``slow`` marker (and their own: ``gallery``, ``arris``,
``browser``) so that ``pytest -m "not slow"`` is the fast loop. Marking here, by module, keeps one
rule instead of a decorator on every test.

Tests marked ``heavy`` (arris reading the fitted parts' many-thousand-pole files in full, minutes
each) are skipped unless ``--heavy`` is given: ``make test-heavy`` runs them.
"""
from __future__ import annotations

import pytest

#: test module -> markers every test in it carries
_MODULE_MARKERS = {
    "test_gallery.py": ("slow", "gallery"),
    "test_export_arris.py": ("slow", "arris"),
    # real builds in child processes: concurrent runs, kills, full disks, fuzzed inputs
    "test_reliability_outdir.py": ("slow",),
    "test_fuzz.py": ("slow",),
    "test_flat_gallery.py": ("slow",),
    "test_interop_report.py": ("slow",),
}

#: single tests that took 0.7 s or more each on the 2-core machine (module::name, any parameters);
#: `make test-fast` leaves them out to stay under 90 s, `make test` runs them
_SLOW_TESTS = {
    "test_brep_build.py::test_analytic_mug_module_builds_the_same_solid",
    "test_brep_build.py::test_example_6_6_square_along_a_path_is_a_capped_solid",
    "test_brep_layering.py::test_importing_brep_does_not_import_scipy",
    "test_brep_props.py::test_compound_of_several_solids",
    "test_brep_props.py::test_thickened_bspline_patch",
    "test_check.py::test_approximated_helical_sweep_passes_within_its_tolerance",
    "test_check.py::test_ruled_surface_with_a_cusp_passes_area_at_1e9",
    "test_check.py::test_self_intersection_timeout_is_reported_not_hidden",
    "test_check.py::test_square_swept_along_too_tight_helix_fails",
    "test_cli.py::test_build_passes_exit_0_and_writes",
    "test_cli.py::test_console_script_check_json_on_a_real_example",
    "test_cli.py::test_failing_check_exit_1",
    "test_cli.py::test_gallery_runs_every_script_of_a_folder",
    "test_coons.py::test_linear_coons_derivatives_match_fd_and_grid",
    "test_export.py::test_item_forms_and_overrides",
    "test_forked.py::test_the_helper_and_its_jobs_end_with_the_caller",
    "test_forked.py::test_the_helper_keeps_none_of_its_callers_files",
    "test_forked.py::test_without_process_file_descriptors_the_helper_polls_its_jobs",
    "test_interop_against.py::test_a_build123d_sweep_from_step_is_measured_as_brepextrema_measures_it",
    "test_interop_against.py::test_check_against_an_edited_part",
    "test_interop_against.py::test_console_script_check_against_json",
    "test_interop_against.py::test_several_files_go_to_their_parts_by_name",
    "test_interop_frames.py::test_frenet_sweep_is_off_near_the_inflection",
    "test_packaging.py::test_one_ocp_distribution_and_both_cad_libraries_import",
    "test_parallel.py::test_unreachable_scheduler_is_a_user_error",
    "test_pipeline.py::test_progress_bar_on_stream",
    "test_pipeline.py::test_run_writes_report_and_counts",
    "test_pipeline.py::test_two_runs_in_one_process_write_the_same_folder",
    "test_reliability_scripts.py::test_endless_loop_is_stopped_at_the_time_limit",
    "test_reliability_scripts.py::test_endless_parts_function_is_stopped_too",
    "test_waits.py::test_a_signal_taken_by_another_thread_ends_the_wait_inside_it",
    "test_waits.py::test_the_plain_wait_does_not_see_it_in_time",
}


def pytest_addoption(parser):
    parser.addoption("--heavy", action="store_true",
                     help="also run the tests marked heavy (minutes each; make test-heavy)")


def pytest_collection_modifyitems(config, items):
    skip_heavy = pytest.mark.skip(reason="heavy: run with --heavy (make test-heavy)")
    for item in items:
        if "heavy" in item.keywords and not config.getoption("--heavy"):
            item.add_marker(skip_heavy)
        for name in _MODULE_MARKERS.get(item.path.name, ()):
            item.add_marker(getattr(pytest.mark, name))
        if f"{item.path.name}::{item.originalname}" in _SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
        if "browser" in item.name or "chromium" in item.name:
            item.add_marker(pytest.mark.browser)
            item.add_marker(pytest.mark.slow)
