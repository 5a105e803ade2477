"""keypose in Blender: pick the key poses of the active armature's action (docs/blender.md).

The add-on only translates: it samples the action into a keypose.Motion, hands the operator's
options to keypose.extract (the library decides everything), and writes the keys it returns as a
new action. The module is keypose_blender, so that it does not shadow the keypose package.
"""

bl_info = {
    "name": "keypose: key poses of an action",
    "author": "keypose",
    "version": (1, 0, 0),
    "blender": (3, 4, 0),
    "location": "Graph Editor / Dope Sheet > Key > Extract Key Poses; 3D View > Pose > Extract Key Poses",
    "description": "Picks the key poses of the active armature's action with keypose and writes them as a new action",
    "category": "Animation",
}

import json
import re
import struct

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from . import action_io

# The selector names, from the package when it loads (keypose.selectors()); the add-on still
# registers without it, and the operator then says why it cannot run.
try:
    import keypose as _keypose

    _METHODS = [(s["name"], s["name"], s["description"]) for s in _keypose.selectors()]
    _IMPORT_ERROR = ""
except ImportError as e:  # reported by the operator, not raised at registration
    _METHODS = [("cosine", "cosine", "the paper's method")]
    _IMPORT_ERROR = f"the keypose Python package is not installed where Blender finds it ({e}); " \
                    "run scripts/install-blender-addon.sh"

_INTERPOLATIONS = [
    ("nlerp", "nlerp", "quaternion components blended and normalised: what Blender plays from the "
     "written LINEAR quaternion keys, so the errors shown are the errors of what plays"),
    ("slerp", "slerp", "measured with slerp; Blender plays nlerp between the written keys"),
    ("cubic", "cubic", "measured with cubic Hermite; Blender plays nlerp between the written keys"),
    ("linear", "linear", "the paper's Euler lerp; Blender plays nlerp between the written keys"),
]
_OBJECTIVES = [("e", "e", "the paper's E"), ("position", "position", "the joint position error in cm")]


def _armature_and_action(context):
    obj = context.active_object
    if obj is None or obj.type != "ARMATURE":
        raise action_io.ActionError("the active object is not an armature: select the armature whose action "
                                    "keypose should read")
    action = obj.animation_data.action if obj.animation_data else None
    if action is None:
        raise action_io.ActionError(f"armature {obj.name} has no action")
    return obj, action


def _joint_rules(name, text):
    """The rules `PATTERN=VALUE, PATTERN=VALUE ...` (separated by commas or spaces) as the dict
    {pattern: value} keypose.extract takes. Only the text is split here, as the CLI splits its
    --joint-error / --joint-angle (the pattern is everything before the last '='); whether a value
    is a bound and a pattern matches a joint is the library's to say."""
    rules = {}
    for rule in re.split(r"[,\s]+", text.strip()):
        if not rule:
            continue
        pattern, eq, value = rule.rpartition("=")
        if not eq or not pattern or not value:
            raise ValueError(f"{name} {rule}: expected PATTERN=VALUE (a glob on joint names, e.g. '*Hand*=1')")
        if pattern in rules:  # a dict holds one bound per pattern: a second one would be lost
            raise ValueError(f"{name} {rule}: the pattern {pattern} is given twice")
        try:
            rules[pattern] = float(value)
        except ValueError:
            raise ValueError(f"{name} {rule}: {value} is not a number") from None
    return rules


def _as_typed(value):
    """The decimal a FloatProperty was given. Blender keeps float properties as 32-bit floats, so
    0.3 reads back as 0.30000001192092896; handed on as it is, a 0.3 cm bound would be a looser
    bound than the CLI's --max-error 0.3. The shortest decimal that rounds to the same float32 is
    what was typed (or set from Python) and goes to keypose, as the CLI passes its argument."""
    for digits in range(1, 10):  # 9 significant digits always tell float32s apart
        shortest = float(f"{value:.{digits}g}")
        if struct.unpack("f", struct.pack("f", shortest))[0] == value:
            return shortest
    return value


def _options(op):
    """The operator's properties as keypose.extract's arguments; 0 means not set."""
    options = {"method": op.method, "alpha": _as_typed(op.alpha), "interp": op.interp, "seed": op.seed,
               "keep_tpose": op.keep_tpose}
    if op.keys:
        options["keys"] = op.keys
    if op.ratio:
        options["ratio"] = _as_typed(op.ratio)
    if op.max_error_cm:
        options["max_error_cm"] = _as_typed(op.max_error_cm)
    if op.max_angle_deg:
        options["max_angle_deg"] = _as_typed(op.max_angle_deg)
    if op.objective != "e":
        options["objective"] = op.objective
    if op.unit_cm:
        options["unit_cm"] = _as_typed(op.unit_cm)
    if op.max_segment:
        options["max_segment"] = op.max_segment
    if op.max_contact_error_cm:
        options["max_contact_error_cm"] = _as_typed(op.max_contact_error_cm)
    for name in ("joint_error", "joint_angle"):
        rules = _joint_rules(name, getattr(op, name))
        if rules:
            options[name] = rules
    return options


def _promise_lines(promises):
    """The panel's lines for the promises' outcome, worded as the CLI's `promises:` line: from the
    `promises` entry of Extraction.to_dict() (docs/cli.md), the contact promise's bound and measured
    max, then each rule's, each met or NOT met."""
    if not promises:
        return []
    lines = []
    contact = promises.get("contact")
    if contact:
        lines.append(f"contacts <= {contact['max_cm']:g} cm: {contact['measured_max_cm']:.3f} "
                     f"({'met' if contact['met'] else 'NOT met'})")
    for rule in promises.get("joints", []):
        parts = []
        if rule.get("max_error_cm") is not None:
            parts.append(f"<= {rule['max_error_cm']:g} cm: {rule['measured_max_cm']:.3f}")
        if rule.get("max_angle_deg") is not None:
            parts.append(f"<= {rule['max_angle_deg']:g} deg: {rule['measured_max_deg']:.3f}")
        count = len(rule["joints"])
        lines.append(f"{rule['pattern']} ({count} joint{'' if count == 1 else 's'}) {', '.join(parts)} "
                     f"({'met' if rule['met'] else 'NOT met'})")
    return lines


class KEYPOSE_OT_extract_keys(bpy.types.Operator):
    """Pick the key poses of the active armature's action and write them as a new action"""

    bl_idname = "keypose.extract_keys"
    bl_label = "Extract Key Poses"
    bl_options = {"REGISTER", "UNDO"}

    method: EnumProperty(name="method", items=_METHODS, description="key selector (keypose --method)")
    alpha: FloatProperty(name="alpha", default=0.95, min=-1.0, max=1.0,
                         description="cosine threshold (--alpha)")
    keys: IntProperty(name="keys", default=0, min=0, description="exactly this many keys (--keys); 0: not set")
    ratio: FloatProperty(name="ratio", default=0.0, min=0.0, max=100.0,
                         description="keys as a percentage of the analysed frames (--ratio); 0: not set")
    max_error_cm: FloatProperty(name="max_error_cm", default=0.0, min=0.0,
                                description="fewest keys within this joint position error in cm (--max-error); "
                                            "0: not set")
    max_angle_deg: FloatProperty(name="max_angle_deg", default=0.0, min=0.0,
                                 description="and within this joint angle error in degrees (--max-angle); 0: not set")
    interp: EnumProperty(name="interp", items=_INTERPOLATIONS, default="nlerp",
                         description="reconstruction between keys (--interp)")
    objective: EnumProperty(name="objective", items=_OBJECTIVES, default="e",
                            description="what method optimal minimises (--objective)")
    max_segment: IntProperty(name="max_segment", default=0, min=0,
                             description="optimal --objective position: at most this many frames between keys; "
                                         "0: not set")
    seed: IntProperty(name="seed", default=1, min=0, description="seed of the randomised selectors (--seed)")
    keep_tpose: BoolProperty(name="keep_tpose", default=False,
                             description="analyse a leading T-pose frame too (--keep-tpose)")
    up: EnumProperty(name="up", default="Y", items=[
        ("Y", "Y", "Y up, as the BVH, FBX and glTF files Blender imports: their default axis conversion undone, "
                   "so the keys equal keypose extract on the file"),
        ("Z", "Z", "Blender's world axes, Z up")], description="the axes keypose reads the armature in")
    positions: EnumProperty(name="positions", default="moving", items=[
        ("moving", "moving", "position channels for the root and the bones whose location moves, as keypose reads "
                             "FBX and glTF files (Blender's FBX and glTF importers key a location on every bone)"),
        ("keyed", "keyed", "position channels for the root and every bone whose location the action keys, as a "
                           "BVH file's (Blender's BVH importer keys exactly those)")],
        description="which bones' locations keypose reads as position channels")
    unit_cm: FloatProperty(name="unit_cm", default=0.0, min=0.0,
                           description="centimetres per armature unit (--unit-cm); 0: detected")
    max_contact_error_cm: FloatProperty(name="max_contact_error_cm", default=0.0, min=0.0,
                                        description="every standing foot joint within this many cm of the "
                                                    "source on every contact frame (--max-contact-error); "
                                                    "0: not set")
    joint_error: StringProperty(name="joint_error", default="",
                                description="promises per joint, PATTERN=CM separated by commas or spaces, "
                                            "e.g. '*Hand*=1, *Foot*=0.5' (--joint-error); empty: none")
    joint_angle: StringProperty(name="joint_angle", default="",
                                description="promises per joint, PATTERN=DEG separated by commas or spaces, "
                                            "e.g. '*Leg=3' (--joint-angle); empty: none")

    def execute(self, context):
        if _IMPORT_ERROR:
            self.report({"ERROR"}, _IMPORT_ERROR)
            return {"CANCELLED"}
        try:
            obj, source = _armature_and_action(context)
            render = context.scene.render
            sampled = action_io.SampledAction(obj, source, render.fps_base / render.fps, self.up,
                                               self.positions)
            extraction = _keypose.extract(sampled.motion, **_options(self))
            written = action_io.write_keys(obj, source, sampled, extraction.keys.tolist(), f"{source.name}.keys")
        except (action_io.ActionError, _keypose.Error, ValueError, TypeError) as e:
            self.report({"ERROR"}, f"keypose: {e}")
            return {"CANCELLED"}
        summary = extraction.to_dict()
        error = summary["error"]
        written["keypose_source_rotation_modes"] = {pb.name: pb.rotation_mode for pb in obj.pose.bones}
        written["keypose_keys"] = extraction.key_count
        written["keypose_E"] = extraction.E
        written["keypose_mean_cm"] = extraction.position_mean_cm
        written["keypose_max_cm"] = extraction.position_max_cm
        written["keypose_worst_joint"] = str(error.get("worst_joint", ""))
        written["keypose_method"] = extraction.method
        written["keypose_interp"] = self.interp
        # JSON text: an ID property holds no None (a promise not given is null).
        written["keypose_promises"] = json.dumps(summary.get("promises"))
        for pb in obj.pose.bones:
            pb.rotation_mode = "QUATERNION"
        obj.animation_data.action = written
        promises = "; ".join(_promise_lines(summary.get("promises")))
        promises = f"; promises: {promises}" if promises else ""
        self.report({"INFO"}, f"keypose: {extraction.key_count} keys of {extraction.frames} frames, E "
                              f"{extraction.E:.6g}, mean {extraction.position_mean_cm:.3f} cm, max "
                              f"{extraction.position_max_cm:.3f} cm ({written['keypose_worst_joint']}); action "
                              f"{written.name}{promises}")
        if self.interp != "nlerp":
            self.report({"WARNING"}, f"keypose: errors measured with {self.interp}; Blender plays nlerp between "
                                     "the written keys (choose interp nlerp for the errors of what plays)")
        return {"FINISHED"}


class KEYPOSE_OT_restore_action(bpy.types.Operator):
    """Give the armature back the action the keys were extracted from"""

    bl_idname = "keypose.restore_action"
    bl_label = "Restore Original Action"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        obj = context.active_object
        action = obj.animation_data.action if obj is not None and obj.animation_data else None
        source_name = action.get("keypose_source_action") if action is not None else None
        if source_name is None:
            self.report({"ERROR"}, "keypose: the active armature's action was not written by keypose")
            return {"CANCELLED"}
        source = bpy.data.actions.get(source_name)
        if source is None:
            self.report({"ERROR"}, f"keypose: the original action {source_name} no longer exists")
            return {"CANCELLED"}
        modes = action.get("keypose_source_rotation_modes", {})
        for pb in obj.pose.bones:
            if pb.name in modes:
                pb.rotation_mode = modes[pb.name]
        obj.animation_data.action = source
        self.report({"INFO"}, f"keypose: action {source.name} restored")
        return {"FINISHED"}


class KEYPOSE_PT_keys(bpy.types.Panel):
    """What the keys of the active armature's action cost"""

    bl_label = "keypose"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "keypose"

    def draw(self, context):
        layout = self.layout
        layout.operator(KEYPOSE_OT_extract_keys.bl_idname)
        obj = context.active_object
        action = obj.animation_data.action if obj is not None and obj.animation_data else None
        if action is None or "keypose_keys" not in action:
            layout.label(text="no keypose keys on the active armature")
            return
        col = layout.column(align=True)
        col.label(text=f"{action['keypose_keys']} keys ({action['keypose_method']}, {action['keypose_interp']})")
        col.label(text=f"E {action['keypose_E']:.6g}")
        col.label(text=f"mean {action['keypose_mean_cm']:.3f} cm, max {action['keypose_max_cm']:.3f} cm")
        col.label(text=f"worst joint {action['keypose_worst_joint']}")
        for line in _promise_lines(json.loads(action.get("keypose_promises", "null"))):
            col.label(text=line)
        layout.operator(KEYPOSE_OT_restore_action.bl_idname)


class KEYPOSE_PT_keys_graph(KEYPOSE_PT_keys):
    bl_space_type = "GRAPH_EDITOR"


class KEYPOSE_PT_keys_dopesheet(KEYPOSE_PT_keys):
    bl_space_type = "DOPESHEET_EDITOR"


def _menu(self, context):
    self.layout.separator()
    self.layout.operator(KEYPOSE_OT_extract_keys.bl_idname)
    self.layout.operator(KEYPOSE_OT_restore_action.bl_idname)


_CLASSES = (KEYPOSE_OT_extract_keys, KEYPOSE_OT_restore_action, KEYPOSE_PT_keys, KEYPOSE_PT_keys_graph,
            KEYPOSE_PT_keys_dopesheet)
_MENUS = ("GRAPH_MT_key", "DOPESHEET_MT_key", "VIEW3D_MT_pose")


def register():
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    for menu in _MENUS:
        getattr(bpy.types, menu).append(_menu)


def unregister():
    for menu in _MENUS:
        getattr(bpy.types, menu).remove(_menu)
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
