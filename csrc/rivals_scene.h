/*
 * rivals_scene.h - scenes: characters with world poses and action sets, two
 * teams, the team rule, shooting and capture, driven by trained models.
 * Included by rivals.h; do not include it directly.
 */
#ifndef RIVALS_SCENE_H
#define RIVALS_SCENE_H

#endif
