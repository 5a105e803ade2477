#pragma once
// Pictures of a motion and of an extraction, as hand-written SVG text (keypose_render; drawing
// never lives in the core library). One include for all of them; each part has a header of its
// own:
//   up_axis.h           the up axis and facing of a drawing (world to drawing coordinates)
//   pose_track.h        the poses as points in drawing coordinates, their bones and centring joint
//   key_strip.h         the camera (View) and the key-pose strip of stick figures
//   plots.h             line plots: similarity, per-frame position error, method comparison
//   similarity_curve.h  the similarity to the current key that the similarity plot draws
//   svg_text.h          XML escaping and text widths for the layouts
//   png.h               PNG through rsvg-convert

#include "keypose/key_strip.h"
#include "keypose/plots.h"
#include "keypose/png.h"
#include "keypose/pose_track.h"
#include "keypose/similarity_curve.h"
#include "keypose/svg_text.h"
#include "keypose/up_axis.h"
