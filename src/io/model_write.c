/* Writing a suspension definition back as an INI file (the output of `ihsim size`).
 * Invariant: ih_suspension_load of the written file gives back the same definition to 9
 * significant digits (every key the loader reads is written). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/seal.h"
#include "io/defs_public.h"
#include "io/model_files.h"

static void valve(FILE *f, const char *pre, const ih_valve_def *v) {
    fprintf(f, "%s_bleed_m2 = %.9g\n", pre, v->bleed_m2);
    if (v->comp_m2 > 0 || v->reb_m2 > 0) {
        fprintf(f, "%s_comp_m2 = %.9g\n%s_reb_m2 = %.9g\n", pre, v->comp_m2, pre, v->reb_m2);
        fprintf(f, "%s_crack_comp_Pa = %.9g\n%s_open_comp_Pa = %.9g\n", pre, v->crack_comp_Pa, pre, v->open_comp_Pa);
        fprintf(f, "%s_crack_reb_Pa = %.9g\n%s_open_reb_Pa = %.9g\n", pre, v->crack_reb_Pa, pre, v->open_reb_Pa);
    }
}

static void design(FILE *f, const def_design *d) {
    fprintf(f, "[design]\np0_Pa = %.9g\narea_ratio = %.9g\nf_bounce_Hz = %.9g\n", d->p0_Pa, d->area_ratio, d->f_bounce_Hz);
    if (d->naxle == 2) {
        fprintf(f, "sprung_mass_front_kg = %.9g\nsprung_mass_rear_kg = %.9g\n", d->m_corner_kg[0], d->m_corner_kg[1]);
        fprintf(f, "strut_half_spacing_front_m = %.9g\nstrut_half_spacing_rear_m = %.9g\n", d->ts_m[0], d->ts_m[1]);
    } else { /* three or more axles: the numbered keys, axle by axle */
        for (int a = 0; a < d->naxle; a++)
            fprintf(f, "sprung_mass_%d_kg = %.9g\nstrut_half_spacing_%d_m = %.9g\n", a + 1, d->m_corner_kg[a], a + 1, d->ts_m[a]);
    }
    fprintf(f, "lf_m = %.9g\nlr_m = %.9g\nzeta_crack = %.9g\nzeta_open = %.9g\n", d->lf_m, d->lr_m, d->zeta_crack,
            d->zeta_open);
    fprintf(f, "v_crack_mps = %.9g\nv_open_mps = %.9g\ndead_length_m = %.9g\ngas3_length_m = %.9g\n", d->v_crack_mps,
            d->v_open_mps, d->dead_length_m, d->gas3_length_m);
    fprintf(f, "oil_pipe_diameter_m = %.9g\ngas_pipe_diameter_m = %.9g\n", d->oil_pipe_d_m, d->gas_pipe_d_m);
    if (d->bar_match[0]) fprintf(f, "bar_match = %s\n", d->bar_match);
    if (d->note[0]) fprintf(f, "note = %s\n", d->note);
    fprintf(f, "\n");
}

void io_suspension_write(FILE *f, const def_suspension *s, const char *comment) {
    if (comment && comment[0]) fprintf(f, "%s", comment);
    fprintf(f, "[suspension]\nname = %s\n\n", s->name);
    const ih_fluid_def *fl = &s->fluid;
    fprintf(f, "[fluid]\nrho_kg_per_m3 = %.9g\nmu_Pa_s = %.9g\nbeta_Pa = %.9g\nCd = %.9g\ngas_n = %.9g\n", fl->rho_kg_per_m3,
            fl->mu_Pa_s, fl->beta_Pa, fl->Cd, fl->gas_n);
    fprintf(f, "laminar_delta = %.9g\np_cav_Pa = %.9g\n", fl->laminar_delta, fl->p_cav_Pa);
    if (fl->gas_T_K != 293.15) fprintf(f, "gas_T_K = %.9g\n", fl->gas_T_K);
    if (fl->oil_name[0]) fprintf(f, "oil_name = %s\n", fl->oil_name);
    if (fl->oil_nu40_cSt > 0)
        fprintf(f, "oil_nu40_cSt = %.9g\noil_nu100_cSt = %.9g\n", fl->oil_nu40_cSt, fl->oil_nu100_cSt);
    fprintf(f, "\n");
    if (s->design.present) design(f, &s->design);
    if (s->vpi.present)
        fprintf(f, "[vpi]\nbounce = %g\nroll = %g\npitch = %g\nwarp = %g\n\n", s->vpi.bounce, s->vpi.roll, s->vpi.pitch,
                s->vpi.warp);
    for (int c = 0; c < s->nstrut; c++) {
        const ih_strut_def *t = &s->strut[c];
        fprintf(f, "[strut.%s]\ntype = %s\n", ih_station_name(s->nstrut / 2, c), t->type == IH_STRUT_A ? "A" : "B");
        fprintf(f, "A1_m2 = %.9g\nA3_m2 = %.9g\nV10_m3 = %.9g\nV20_m3 = %.9g\nV30_m3 = %.9g\nV40_m3 = %.9g\n", t->A1_m2,
                t->A3_m2, t->V10_m3, t->V20_m3, t->V30_m3, t->V40_m3);
        fprintf(f, "p0_Pa = %.9g\n", t->p0_Pa);
        if (t->type == IH_STRUT_A || t->p3_Pa > 0) fprintf(f, "p3_Pa = %.9g\n", t->p3_Pa);
        valve(f, "a12", &t->a12);
        if (t->a13.bleed_m2 > 0) valve(f, "a13", &t->a13);
        fprintf(f, "bump_stop_m = %.9g\nrebound_stop_m = %.9g\nstop_k_N_per_m = %.9g\nstop_ramp_m = %.9g\n", t->bump_m,
                t->rebound_m, t->stop_k_N_per_m, t->stop_ramp_m);
        if (fl_seal_on(t))
            fprintf(f, "friction_coulomb_N = %.9g\nfriction_pressure_m2 = %.9g\nfriction_static_ratio = %.9g\n"
                    "friction_stribeck_mps = %.9g\nfriction_viscous_Ns_per_m = %.9g\nfriction_smoothing_mps = %.9g\n",
                    t->friction_coulomb_N, t->friction_pressure_m2, t->friction_static_ratio, t->friction_stribeck_mps,
                    t->friction_viscous_Ns_per_m, t->friction_smoothing_mps);
        if (t->gas4_model == IH_GAS_THERMAL) fprintf(f, "gas4_model = thermal\ngas4_tau_s = %.9g\n", t->gas4_tau_s);
        if (t->gas3_model == IH_GAS_THERMAL) fprintf(f, "gas3_model = thermal\ngas3_tau_s = %.9g\n", t->gas3_tau_s);
        if (t->gas4_eos == IH_EOS_NITROGEN) fprintf(f, "gas4_eos = nitrogen\n");
        if (t->gas3_eos == IH_EOS_NITROGEN) fprintf(f, "gas3_eos = nitrogen\n");
        fprintf(f, "\n");
    }
    for (int k = 0; k < s->npipe; k++) {
        const ih_pipe_def *p = &s->pipe[k];
        const char *a = ih_station_name(s->nstrut / 2, p->corner_a), *b = ih_station_name(s->nstrut / 2, p->corner_b);
        fprintf(f, "[pipe.%s_%d-%s_%d]\nfrom = %s.%d\nto = %s.%d\nlength_m = %.9g\ndiameter_m = %.9g\n", a, p->port_a, b,
                p->port_b, a, p->port_a, b, p->port_b, p->length_m, p->diameter_m);
        if (p->inertance) fprintf(f, "inertance = true\n");
        fprintf(f, "\n");
    }
    static const char *const axle[2] = { "front", "rear" };
    for (int a = 0; a < s->nstrut / 2; a++) {
        if (!(s->bar_Nm_per_rad[a] > 0)) continue;
        if (s->nstrut == 4) fprintf(f, "[bar.%s]\nk_Nm_per_rad = %.9g\n\n", axle[a], s->bar_Nm_per_rad[a]);
        else fprintf(f, "[bar.%d]\nk_Nm_per_rad = %.9g\n\n", a + 1, s->bar_Nm_per_rad[a]);
    }
}

ih_status ih_suspension_write(FILE *f, const ih_suspension_def *s, const char *comment) {
    if (!f || !s) { ih_set_error("ih_suspension_write: %s is NULL", f ? "s" : "f"); return IH_ERR_INPUT; }
    def_suspension *e = malloc(sizeof *e);
    if (!e) { ih_set_error("out of memory"); return IH_ERR_IO; }
    ih_status st = defs_suspension_in("ih_suspension_write", s, e);
    if (st == IH_OK) io_suspension_write(f, e, comment);
    free(e);
    if (st == IH_OK && ferror(f)) { ih_set_error("ih_suspension_write: write error"); st = IH_ERR_IO; }
    return st;
}
