/*
 * rivals_clip.h - motion clips: BVH files, root motion on the ground, loop
 * windows, turning variants, procedural clips and animation out.  Included by
 * rivals.h; do not include it directly.
 */
#ifndef RIVALS_CLIP_H
#define RIVALS_CLIP_H

#endif
