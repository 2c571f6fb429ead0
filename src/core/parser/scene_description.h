// SceneDescription: the parsed scene with nothing dropped.
//
// Two views of the same parse:
//  * `directives`: every statement in file order (Include expanded in place),
//    with its arguments, parameters and SourceSpan. The scene rewriter and
//    --cat work from this view.
//  * the entity tables (camera, shapes, lights, materials, ...): the graphics
//    state applied as pbrt-v3 applies it (CTM, reverse orientation, current
//    material, area light, media, object definitions). The SceneBuilder
//    builds the renderable Scene from these.
// Every entity keeps the index of the directive it came from, so an
// optimizer's answer about light k maps straight back to the text to change.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "math/animated_transform.h"
#include "math/transform.h"
#include "parser/paramset.h"
#include "parser/source.h"

namespace lsc {

enum class DirectiveKind : uint8_t {
  Identity, Translate, Scale, Rotate, LookAt, CoordinateSystem, CoordSysTransform, Transform,
  ConcatTransform, TransformTimes, ActiveTransform, ReverseOrientation, Camera, Sampler, Film,
  PixelFilter, Integrator, Accelerator, MakeNamedMedium, MediumInterface, WorldBegin, WorldEnd,
  AttributeBegin, AttributeEnd, TransformBegin, TransformEnd, Attribute, Shape, ObjectBegin,
  ObjectEnd, ObjectInstance, LightSource, AreaLightSource, Material, MakeNamedMaterial,
  NamedMaterial, Texture, Include
};
const char *DirectiveName(DirectiveKind k);
bool ParseDirectiveName(std::string_view s, DirectiveKind *k);

struct Directive {
  DirectiveKind kind = DirectiveKind::Identity;
  SourceSpan span;         // keyword through the last argument/parameter
  SourceSpan keywordSpan;  // just the keyword
  std::vector<double> numbers;           // Translate(3) Scale(3) Rotate(4) LookAt(9) Transform(16) ...
  std::vector<std::string> strings;      // quoted arguments (type/name, Texture's 3, MediumInterface's 1-2, ...)
  std::vector<SourceSpan> argSpans;      // one per numeric or string argument, in order
  ParamSet params;
  int fileIndex = -1;                    // file the statement is in (== span.file)
  int includedFile = -1;                 // for Include: index of the file it pulled in
  // pbrt-v3 reads one token stream across Include boundaries, so a
  // statement can start at the end of an Included file and take more
  // parameters after the Include (the corpus cloud scene does). Then span
  // covers only the part in the keyword's file and this is true.
  bool crossesFiles = false;
};

// pbrt-v3 keeps two CTMs (shutter open and close); they differ only when
// ActiveTransform was used. Each pair is a math/animated_transform.h
// AnimatedTransform (start, end, TransformTimes).

struct MediumInterfaceNames {
  std::string inside, outside;  // "" = vacuum
  bool IsTransition() const { return inside != outside; }
};

// A plugin-style statement: Camera, Sampler, Film, PixelFilter, Integrator,
// Accelerator, Shape, LightSource, Material, ...
struct Entity {
  std::string type;       // "perspective", "sphere", "matte", ...; "" when not given
  ParamSet params;
  int directive = -1;     // index into SceneDescription::directives; -1 = default
  SourceSpan span;        // == directives[directive].span
};

struct CameraEntity : Entity {
  AnimatedTransform cameraToWorld;   // inverse of the CTM at Camera
  std::string medium;                // outside medium current at WorldEnd (pbrt-v3 behaviour 19)
};

struct TextureEntity : Entity {    // type = texture class ("checkerboard", ...)
  std::string name;
  bool isFloat = false;            // "float" vs "spectrum"/"color"
  Transform textureToWorld;        // the CTM at the Texture directive
};

struct MaterialEntity : Entity {   // type = material name ("matte"); for MakeNamedMaterial from "string type"
  std::string name;                // MakeNamedMaterial name; "" for Material
  // Texture-typed params have Param::texture resolved against the texture
  // scope current at the Material / MakeNamedMaterial directive (pbrt-v3
  // creates the material right there; a Shape's own texture parameters are
  // resolved at the Shape).
  int namedMaterial1 = -1, namedMaterial2 = -1;  // mix material inputs, resolved
  // Shapes that come before any Material statement use pbrt-v3's default
  // "matte" material: the parser then adds one synthetic entry with
  // directive == -1, type "matte" and no parameters.
  bool IsSyntheticDefault() const { return directive < 0; }
};

struct MediumEntity : Entity {     // type from "string type"
  std::string name;
  Transform mediumToWorld;
};

struct LightEntity : Entity {      // type = "point", ... ; "diffuse" for area lights
  bool isArea = false;
  AnimatedTransform lightToWorld;  // CTM at the statement
  std::string outsideMedium;       // of the MediumInterface current at the statement
  std::string lightGroup;          // "string lightgroup" if given, else ""
  bool reverseOrientation = false; // graphics state at AreaLightSource
  std::vector<int> shapes;         // area lights: the shapes that emit it
  int object = -1;                 // inside ObjectBegin: index into objects
};

struct ShapeEntity : Entity {
  AnimatedTransform objectToWorld;
  bool reverseOrientation = false;
  int material = -1;               // index into materials; -1 = "none"/"" (interface)
  int areaLight = -1;              // index into lights, -1 = not emissive
  MediumInterfaceNames media;
  int object = -1;                 // inside ObjectBegin: index into objects
};

struct ObjectEntity {
  std::string name;
  std::vector<int> shapes;         // indices into shapes
  int directive = -1;              // the ObjectBegin
  SourceSpan span;
};

struct InstanceEntity {
  std::string name;
  int object = -1;                 // index into objects (-1: unknown name, warned)
  AnimatedTransform instanceToWorld;
  int directive = -1;
  SourceSpan span;
};

struct Diagnostic {
  enum class Severity { Note, Warning, Error } severity = Severity::Warning;
  SourceSpan span;
  std::string message;  // without location prefix
};

struct SceneDescription {
  SourceFiles files;
  std::string searchDirectory;     // directory of the first top-level file (behaviour 6)
  std::vector<Directive> directives;

  // Rendering options (before WorldBegin). Unset ones have directive == -1
  // and type "" (the builder applies pbrt-v3's defaults).
  CameraEntity camera;
  Entity sampler, film, filter, integrator, accelerator;
  AnimatedTransform worldToCamera; // CTM at Camera (== inverse cameraToWorld)
  float transformStartTime = 0, transformEndTime = 1;
  std::map<std::string, Transform> namedCoordinateSystems;  // incl. "camera"

  std::vector<TextureEntity> textures;
  std::vector<MaterialEntity> materials;
  std::vector<MediumEntity> media;
  std::vector<ShapeEntity> shapes;
  std::vector<LightEntity> lights;     // LightSource and AreaLightSource, in file order
  std::vector<ObjectEntity> objects;
  std::vector<InstanceEntity> instances;
  bool sawWorldEnd = false;

  std::vector<Diagnostic> diagnostics;  // warnings and notes from parsing

  // Resolves a file name from the scene against searchDirectory (absolute
  // names are kept).
  std::string ResolvePath(const std::string &name) const;
  // The texture a "texture" parameter names, from the map the consumer
  // wants (pbrt-v3 keeps float and spectrum textures apart): index into
  // textures, or -1 when no texture of that kind and name was in scope.
  int FindTexture(const Param &p, bool wantFloat) const {
    return wantFloat ? p.floatTexture : p.spectrumTexture;
  }
  std::string Location(const SourceSpan &s) const { return files.Location(s); }
};

// True when two parses describe the same scene: the same directives (Include
// statements skipped, since --cat expands them) with equal kinds, arguments
// and parameters (type, name, values), and equal entity tables (types,
// names, parameters, transforms, indices, media, light groups). Spans and
// file tables are not compared. On a difference, *why (if given) says where.
bool EquivalentScenes(const SceneDescription &a, const SceneDescription &b, std::string *why);

}  // namespace lsc
