#pragma once
// Every public header of keypose in one include. The core library (target keypose::keypose):
// reading, features, selectors, reconstruction, errors, results, batch and glTF. render.h and
// report.h (pictures and the HTML report) need keypose::keypose_render as well; they are included
// here too, so a program that uses this header links both. docs/library.md shows a whole program.

#include "keypose/version.h"

#include "keypose/cmu_unit.h"
#include "keypose/error.h"
#include "keypose/field_names.h"
#include "keypose/motion.h"
#include "keypose/name_text.h"

#include "keypose/asf_amc.h"
#include "keypose/bvh.h"
#include "keypose/io.h"
#include "keypose/load.h"
#include "keypose/scene.h"

#include "keypose/features.h"
#include "keypose/kinematics.h"
#include "keypose/tpose.h"
#include "keypose/units.h"

#include "keypose/select.h"
#include "keypose/select_cited.h"
#include "keypose/select_extra.h"
#include "keypose/selectors.h"
#include "keypose/tsne.h"

#include "keypose/contacts.h"
#include "keypose/joint_promise.h"
#include "keypose/metrics.h"
#include "keypose/position_error.h"
#include "keypose/reconstruct.h"

#include "keypose/compare.h"
#include "keypose/extract_settings.h"
#include "keypose/pipeline.h"
#include "keypose/result_json.h"
#include "keypose/workspace.h"

#include "keypose/batch.h"
#include "keypose/gltf.h"

#include "keypose/render.h"
#include "keypose/report.h"
