/*
 * anim.c - animation out: a character's segments in time order, each placed
 * at a world pose, joined into one clip and written as BVH.
 *
 * Placing: a segment's ground track is moved rigidly so that its first frame
 * lands on the start pose; the root keeps its offset from the track.  Seams:
 * the last frame of a segment and the first of the next are the same instant
 * (the next start pose is where the previous segment ends), so the earlier
 * one is dropped, and over `blend` seconds the new segment's joint rotations
 * (and the root's offset from the track) start at the previous segment's last
 * pose and ease into its own motion: R = slerp(I, D, w(t)) R_new(t) with
 * D = R_prev_end R_new_start^-1 and w falling from 1 to 0 as a half cosine.
 * The track itself is never blended, so every segment starts exactly on its
 * world pose.
 */
#include "rv_clip_internal.h"

#include <stdio.h>
#include <string.h>

void rv_anim_opts_init(rv_anim_opts *o)
{
    o->blend = 0.2;
}

static int check(const rv_anim_segment *seg, int n, const rv_anim_opts *o, rv_error *err)
{
    if (!seg || n < 1) return rv_seterr(err, RV_EINVAL, "animation: no segments");
    if (!(o->blend >= 0) || !isfinite(o->blend))
        return rv_seterr(err, RV_EINVAL, "animation: blend must be a number >= 0 (got %g)",
                         o->blend);
    const rv_clip *c0 = seg[0].clip;
    for (int i = 0; i < n; i++) {
        const rv_clip *c = seg[i].clip;
        char why[160];
        if (!c) return rv_seterr(err, RV_EINVAL, "animation: segment %d has no clip", i + 1);
        if (c->nframes < 2)
            return rv_seterr(err, RV_EINVAL, "animation: segment %d has %d frame (need 2 or more)",
                             i + 1, c->nframes);
        if (!isfinite(seg[i].start.x) || !isfinite(seg[i].start.y) || !isfinite(seg[i].start.th))
            return rv_seterr(err, RV_EINVAL, "animation: segment %d starts at a non-finite pose",
                             i + 1);
        if (!rv_clip_same_skeleton(c0, c, why, sizeof why))
            return rv_seterr(err, RV_EINVAL,
                             "animation: segment %d's skeleton differs from segment 1's: %s", i + 1,
                             why);
        if (fabs(c->frame_time - c0->frame_time) > 1e-4 * c0->frame_time) /* 0.01 %: unseen */
            return rv_seterr(err, RV_EINVAL,
                             "animation: segment %d plays at %g fps, segment 1 at %g fps "
                             "(resample it first)",
                             i + 1, 1 / c->frame_time, 1 / c0->frame_time);
        const rv_clip_opts *a = &c->opts, *b = &c0->opts;
        if (a->up != b->up || a->up_sign != b->up_sign || a->forward != b->forward ||
            a->forward_sign != b->forward_sign || a->scale != b->scale)
            return rv_seterr(err, RV_EINVAL,
                             "animation: segment %d was read with other axes or scale than "
                             "segment 1",
                             i + 1);
        char what[64];
        snprintf(what, sizeof what, "animation: segment %d", i + 1);
        if (rv_clip_check_root(c, what, err)) return err ? err->code : RV_EINVAL;
    }
    return RV_OK;
}

rv_clip *rv_anim_build(const rv_anim_segment *seg, int n, const rv_anim_opts *o, int *seg_first,
                       rv_error *err)
{
    rv_anim_opts def;
    if (!o) rv_anim_opts_init(&def), o = &def;
    if (check(seg, n, o, err)) return NULL;
    const rv_clip *c0 = seg[0].clip;
    long total = 1;
    for (int i = 0; i < n; i++) total += seg[i].clip->nframes - 1;
    if (total > 100000000L) {
        rv_seterr(err, RV_EINVAL, "animation: %ld frames is too long", total);
        return NULL;
    }
    rv_clip *out = rv_clip_alloc_like(c0, (int)total, err);
    if (!out) return NULL;
    out->tpose_skipped = 0;
    int nc = c0->nchan, nn = c0->nnodes, K = (int)nearbyint(o->blend / c0->frame_time);
    rv_quat *D = malloc((size_t)nn * sizeof *D);
    double *dv = malloc((size_t)nc * sizeof *dv);
    if (!D || !dv) {
        free(D), free(dv);
        rv_clip_free(out);
        rv_seterr(err, RV_ENOMEM, "out of memory");
        return NULL;
    }
    int o_f = 0;
    double prev_th = 0;
    for (int i = 0; i < n; i++) {
        const rv_clip *c = seg[i].clip;
        rv_pose G0 = c->track[0], S = seg[i].start;
        if (i > 0) S.th = prev_th + rv_wrap_pi(S.th - prev_th); /* a continuous heading */
        double dl = S.th - G0.th, cd = cos(dl), sd = sin(dl);
        int count = i == n - 1 ? c->nframes : c->nframes - 1;
        if (seg_first) seg_first[i] = o_f;
        int kb = i > 0 ? (K < c->nframes - 1 ? K : c->nframes - 1) : 0;
        double dp[3] = {0, 0, 0};
        rv_quat Droot = {1, 0, 0, 0};
        if (kb > 0) {
            /* offsets from the new segment's first pose to the previous one's last */
            const rv_clip *p = seg[i - 1].clip;
            const double *ra = p->data + (size_t)(p->nframes - 1) * (size_t)nc, *rb = c->data;
            for (int k = 0; k < nc; k++) dv[k] = ra[k] - rb[k];
            for (int j = 0; j < nn; j++) {
                const rv_node *nd = &c->nodes[j];
                if (nd->rot3[0] < 0) continue;
                rv_quat qa = rv_quat_from_m3(rv_node_rotation(nd, ra));
                rv_quat qb = rv_quat_from_m3(rv_node_rotation(nd, rb));
                D[j] = rv_quat_mul(qa, rv_quat_conj(qb));
            }
            double oa[3], ob[3];
            rv_m3 Ra, Rb;
            rv_root_relative(p, ra, p->track[p->nframes - 1], oa, &Ra);
            rv_root_relative(c, rb, G0, ob, &Rb);
            for (int k = 0; k < 3; k++) dp[k] = oa[k] - ob[k];
            Droot = rv_quat_mul(rv_quat_from_m3(Ra), rv_quat_conj(rv_quat_from_m3(Rb)));
        }
        for (int f = 0; f < count; f++) {
            const double *src = c->data + (size_t)f * (size_t)nc;
            double *row = out->data + (size_t)(o_f + f) * (size_t)nc;
            memcpy(row, src, (size_t)nc * sizeof *row);
            double w = f < kb ? 0.5 * (1 + cos(RV_PI * f / kb)) : 0;
            rv_quat I = {1, 0, 0, 0};
            if (w > 0) {
                for (int j = 1; j < nn; j++) {
                    const rv_node *nd = &c->nodes[j];
                    for (int k = 0; k < nd->nchan; k++)
                        if (nd->rot3[0] < 0 || !RV_CH_ISROT(nd->chan[k]))
                            row[nd->col + k] += w * dv[nd->col + k];
                    if (nd->rot3[0] < 0) continue;
                    rv_quat q = rv_quat_from_m3(rv_node_rotation(nd, src));
                    q = rv_quat_mul(rv_quat_slerp(I, D[j], w), q);
                    double ref[3] = {src[nd->rot3[0]], src[nd->rot3[1]], src[nd->rot3[2]]};
                    rv_node_set_rotation(nd, rv_m3_from_quat(q), ref, row);
                }
            }
            /* the root: its offset from the track, then the placed track */
            rv_pose g = c->track[f], gp;
            double ox = g.x - G0.x, oy = g.y - G0.y;
            gp.x = S.x + cd * ox - sd * oy;
            gp.y = S.y + sd * ox + cd * oy;
            gp.th = g.th + dl;
            out->track[o_f + f] = gp;
            double off[3];
            rv_m3 Rrel;
            rv_root_relative(c, src, g, off, &Rrel);
            if (w > 0) {
                for (int k = 0; k < 3; k++) off[k] += w * dp[k];
                rv_quat q = rv_quat_mul(rv_quat_slerp(I, Droot, w), rv_quat_from_m3(Rrel));
                Rrel = rv_m3_from_quat(q);
            }
            rv_root_set_relative(out, row, gp, off, Rrel, o_f + f > 0 ? row - nc : src);
        }
        o_f += count;
        /* where this segment ends (its dropped last frame), for the next seam */
        prev_th = c->track[c->nframes - 1].th + dl;
    }
    free(D), free(dv);
    return out;
}

int rv_anim_write(const char *path, const rv_anim_segment *seg, int n, const rv_anim_opts *o,
                  rv_error *err)
{
    rv_clip *c = rv_anim_build(seg, n, o, NULL, err);
    if (!c) return err ? err->code : RV_EINVAL;
    int rc = rv_clip_save(c, path, 6, err);
    rv_clip_free(c);
    return rc;
}
