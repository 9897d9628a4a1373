/* Test runner: runs every registered test, prints failures, ends with "N passed, N failed". */
#include <stdio.h>
#include <string.h>

#include "harness.h"

int th_failures;

#define TESTS(X)                              \
    X(test_valve_area_continuity_symmetry)    \
    X(test_xxh64_reference)                   \
    X(test_orifice_regularisation)            \
    X(test_polytropic_node)                   \
    X(test_network_u1_c1)                     \
    X(test_flat_road_at_rest)                 \
    X(test_u1_bounce_frequency)               \
    X(test_bump_convergence)                  \
    X(test_road_delay_and_track)              \
    X(test_events_and_lift)                   \
    X(test_determinism)                       \
    X(test_trace_off_keeps_metrics)           \
    X(test_solver_failure_keeps_trace)        \
    X(test_bad_inputs)                        \
    X(test_dof_all_configurations)            \
    X(test_fig2_infeasible)                   \
    X(test_vpi_table1)                        \
    X(test_c1_u1_closed_forms)                \
    X(test_paper_section6)                    \
    X(test_a3f_sensitivity)                   \
    X(test_props_cli)                         \
    X(test_tir_measured_truck_tyre)           \
    X(test_tir_cache_follows_edits)           \
    X(test_mf_combined_slip)                  \
    X(test_tir_errors)                        \
    X(test_straight_run)                      \
    X(test_bicycle_model)                     \
    X(test_steady_roll_and_load_transfer)     \
    X(test_braking_pitch_and_transfer)        \
    X(test_braking_limits)                    \
    X(test_events_off_grid)                   \
    X(test_fishhook_convergence)              \
    X(test_sis_fishhook_sweep)                \
    X(test_critical_speed_batch)              \
    X(test_critical_speed_bounds)             \
    X(test_critical_speed_ends)               \
    X(test_table_noise_floor)                 \
    X(test_table_notation)                    \
    X(test_table_docs)                        \
    X(test_table_decades)                     \
    X(test_table_floors)                      \
    X(test_natural_order)                     \
    X(test_demo_table)                        \
    X(test_synth_ranking_floor)               \
    X(test_number_format)                     \
    X(test_number_shortest)                   \
    X(test_default_tolerances)                \
    X(test_batch)                             \
    X(test_road_shapes)                       \
    X(test_csv_road_matches_bump)             \
    X(test_docs_in_sync)                      \
    X(test_size_all_shipped)                  \
    X(test_relaxation_and_inputs)             \
    X(test_iso2631_wk)                        \
    X(test_iso2631_wd_we)                     \
    X(test_iso2631_vdv_mtvv)                  \
    X(test_seat_kinematics)                   \
    X(test_comfort_against_tight_run)         \
    X(test_comfort_against_rows)     \
    X(test_iso8608_random_road)               \
    X(test_random_road_length)                \
    X(test_road_spline)                       \
    X(test_cavitation_floor)                  \
    X(test_quotient_jacobian)                 \
    X(test_broyden_newton)                    \
    X(test_free_decay)                        \
    X(test_counters_span_restarts)            \
    X(test_analytic_jacobian)                 \
    X(test_handling_jacobian)                 \
    X(test_oil_conservation)                  \
    X(test_compliance_symmetry)               \
    X(test_roll_gradient_compliant_tyres)     \
    X(test_damping_from_physics)              \
    X(test_stop_force_closed_form)            \
    X(test_asymmetric_valve)                  \
    X(test_pipe_inertance_frequency)          \
    X(test_laminar_pipe_loss)                 \
    X(test_pipe_flow_inverse)                 \
    X(test_pipe_inertia_ratio)                \
    X(test_relaxation_time_constant)          \
    X(test_measured_tyre_runs)                \
    X(test_vpi_scale_and_feasibility)         \
    X(test_laws_continuous)                   \
    X(test_seal_coulomb_decay)                \
    X(test_seal_law_values)                   \
    X(test_bump_settles_with_friction)        \
    X(test_thermal_step_relaxation)           \
    X(test_thermal_loop_area)                 \
    X(test_thermal_mass_conserved)            \
    X(test_thermal_roll_creep)                \
    X(test_beyond_inputs)                     \
    X(test_beyond_linear)                     \
    X(test_thermal_merged_tau)                \
    X(test_thermal_trim_off_design)           \
    X(test_walther_viscosity)                 \
    X(test_n2_reference_tables)               \
    X(test_n2_eos_vs_reference)               \
    X(test_n2_fit_error)                      \
    X(test_n2_gas_law)                        \
    X(test_n2_static_height)                  \
    X(test_n2_size)                           \
    X(test_n2_inputs)                         \
    X(test_n2_write_gas3)                     \
    X(test_n2_range)                          \
    X(test_seal_viscous_alone)                \
    X(test_seal_pressure_alone)               \
    X(test_seal_static_ratio_alone_refused)   \
    X(test_walther_points_by_hand)            \
    X(test_walther_range_refused)             \
    X(test_thermal_tolerances)                \
    X(test_write_roundtrip_beyond)            \
    X(test_thermal_pipe_line)                 \
    X(test_linear_friction_messages)          \
    X(test_floor_law)                         \
    X(test_orifice_asymptotes)                \
    X(test_tyre_damping_at_trim)              \
    X(test_mf_details)                        \
    X(test_relaxation_rates)                  \
    X(test_vpi_reference)                     \
    X(test_dof_three)                         \
    X(test_compliance_by_hand)                \
    X(test_trim_residual)                     \
    X(test_oil_drift_guard)                   \
    X(test_out_of_range_time)                 \
    X(test_network_volumes)                   \
    X(test_tyre_cannot_pull)                  \
    X(test_tyre_reference_with_asymmetric_loads) \
    X(test_mf_shifts_with_load_and_friction)  \
    X(test_tir_edges)                         \
    X(test_speed_control_anti_windup)         \
    X(test_outputs_transactional)             \
    X(test_batch_robust)                      \
    X(test_first_contact)                     \
    X(test_plot_tools)                        \
    X(test_report_in_browser)                 \
    X(test_report_checks)                     \
    X(test_report_lock_readonly)              \
    X(test_report_frf_option)                 \
    X(test_random_road_outlived)              \
    X(test_csv_injection)                     \
    X(test_iso2631_sine_at_run_grid)          \
    X(test_seat_totals)                       \
    X(test_pipe_inertia_warning)              \
    X(test_plot_style)                        \
    X(test_plot_tools_layout)                 \
    X(test_hostile_generated)                 \
    X(test_hostile_files)                     \
    X(test_hostile_list_roundtrip)            \
    X(test_hostile_options)                   \
    X(test_hostile_api_promises)              \
    X(test_hostile_synth_evaluate)            \
    X(test_hostile_sweep_bounds)              \
    X(test_hostile_long_library_paths)        \
    X(test_hostile_tags)                      \
    X(test_hostile_synth_evaluate_wall)       \
    X(test_hostile_size_floors)               \
    X(test_hostile_boundaries)                \
    X(test_hostile_long_values_echoed)        \
    X(test_hostile_long_stems)                \
    X(test_hostile_synth_evaluate_glob_name)  \
    X(test_outdir_long_paths)                 \
    X(test_outdir_lock)                       \
    X(test_outdir_commit_marker)              \
    X(test_outdir_faults)                     \
    X(test_outdir_manifest_readers)           \
    X(test_outdir_links)                      \
    X(test_outdir_glob_name)                  \
    X(test_outdir_batch_live_writer)          \
    X(test_quarter_car_closed_form)           \
    X(test_frf_against_time_domain)           \
    X(test_road_rms_against_time_domain)      \
    X(test_handling_frf_against_time_domain)  \
    X(test_mode_labels)                       \
    X(test_frf_command)                       \
    X(test_gauss_hermite_moments)             \
    X(test_analysis_api_modes_are_eigenvalues) \
    X(test_analysis_api_frf_low_frequency)    \
    X(test_analysis_api_trim)                 \
    X(test_analysis_api_matches_cli)          \
    X(test_analysis_api_size)                 \
    X(test_analysis_api_errors)               \
    X(test_analysis_api_reentrant)            \
    X(test_model_in_memory)                   \
    X(test_model_create)                      \
    X(test_defs_text_round_trip)              \
    X(test_defs_boundaries)                   \
    X(test_sis_cache)                         \
    X(test_sis_share_api)                     \
    X(test_sis_share_batch)                   \
    X(test_sis_share_critical)                \
    X(test_mf_weighting_reference)            \
    X(test_comfort_poly_vs_dky)               \
    X(test_root_lateral_accel)                \
    X(test_api_bad_arguments)                 \
    X(test_api_struct_sizes)                  \
    X(test_exports_match_headers)             \
    X(test_internal_prefixes)                 \
    X(test_cli_public_includes)               \
    X(test_io_api_files)                      \
    X(test_io_api_fixed_body)                 \
    X(test_io_api_synth)                      \
    X(test_threads_reentrant)                 \
    X(test_embed_example)                     \
    X(test_python_package)                    \
    X(test_install_standalone)                \
    X(test_outputs_synced)                    \
    X(test_synth_counts_brute_force)          \
    X(test_synth_paper_configurations)        \
    X(test_synth_fig2_infeasible)             \
    X(test_synth_strings)                     \
    X(test_synth_canonical_by_strings)        \
    X(test_synth_mirror)                      \
    X(test_synth_roundtrip)                   \
    X(test_synth_command)                     \
    X(test_synth_show_and_errors)             \
    X(test_synth_interrupt)                   \
    X(test_synth_load_cases_closed_form)      \
    X(test_synth_pipe_layout)                 \
    X(test_synth_front_and_score)             \
    X(test_synth_plans)                       \
    X(test_pool_batch_interrupt_resume)       \
    X(test_pool_sweep_jobs)                   \
    X(test_pool_evaluate_is_batch)            \
    X(test_pool_evaluate_wall_no_crash)       \
    X(test_pool_fork_failure_exit_3)          \
    X(test_pool_signal_after_pool)            \
    X(test_docs_numbers)                      \
    X(test_report_odd_traces)                 \
    X(test_plot_paths_with_equals)            \
    X(test_plot_compare_names_units)          \
    X(test_report_tables_digits)              \
    X(test_report_marks_floor)                \
    X(test_md_names_neutralised)              \
    X(test_ranking_ties_natural)              \
    X(test_critical_resolution_bounds)        \
    X(test_report_columns_per_scenario)       \
    X(test_table_mutants)                     \
    X(test_crest_negative_peak)               \
    X(test_seat_axes_weightings)              \
    X(test_crest_flag_rotational)             \
    X(test_pipe_inertia_threshold)            \
    X(test_pipe_inertia_larger_swing)         \
    X(test_metrics_summary_json)              \
    X(test_metrics_names_units)               \
    X(test_metrics_rows_fields)               \
    X(test_metrics_lookup_errors)             \
    X(test_metrics_table_columns) \
    X(test_study_bracket_closed_form)         \
    X(test_study_bracket_hostile)             \
    X(test_study_critical_vs_scan)            \
    X(test_study_critical_stops_and_folders)  \
    X(test_study_critical_hostile)            \
    X(test_study_critical_reentrant)          \
    X(test_study_pareto)                      \
    X(test_study_ranks)                       \
    X(test_study_plan)

#define DECLARE(name) void name(void);
TESTS(DECLARE)

typedef struct { const char *name; void (*fn)(void); } test_entry;
#define ENTRY(name) { #name, name },
static const test_entry tests[] = { TESTS(ENTRY) };

int main(int argc, char **argv) {
    int passed = 0, failed = 0;
    for (size_t i = 0; i < sizeof tests / sizeof tests[0]; i++) {
        if (argc > 1 && !strstr(tests[i].name, argv[1])) continue;
        th_failures = 0;
        tests[i].fn();
        printf("%s %s\n", th_failures ? "FAIL" : "ok  ", tests[i].name);
        fflush(stdout);
        if (th_failures) failed++;
        else passed++;
    }
    if (passed + failed == 0) printf("no test's name contains '%s'\n", argc > 1 ? argv[1] : "");
    printf("%d passed, %d failed\n", passed, failed);
    return failed || passed + failed == 0 ? 1 : 0;
}
