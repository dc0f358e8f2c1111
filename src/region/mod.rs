//! Many fields in one `ascent watch`: the fields (each a scene frame, a radius and the model it
//! runs), which field each aircraft belongs to ([`router`]), and the region frame in which
//! aircraft of different fields are compared and written ([`frame`]). See docs/SCALE.md.
//!
//! [`Region::single`] is the single-scene watch exactly: the router tests the one radius as the
//! tracker always did, and the outputs are in the field's own frame (no map is applied). A
//! region's watch ([`Region::new`], however many fields) writes in a frame of its own, centred
//! on its fields when it starts and kept when fields are added or removed, so that outputs
//! and clients (the live map) never see the frame move.

pub mod field;
pub mod frame;
pub mod router;

use crate::config::Scene;
use crate::error::{Error, Result};
use crate::geo::Projection;

pub use field::{Field, MAX_FIELDS};
use frame::FieldMap;
use router::{Place, Router};

/// The default hysteresis at field borders, km: an aircraft changes field once the other is
/// this much nearer (docs/LIVE.md, "Many fields").
pub const DEFAULT_HYSTERESIS_KM: f64 = 2.0;

/// How far a field's origin may lie from the region frame's, km (docs/LIMITS.md): the
/// quadratic maps hold to a few millimetres there for fields of up to 140 km radius.
pub const MAX_SPAN_KM: f64 = 2000.0;
/// The largest error a field's map may have, km: beyond it the field is refused.
pub const MAX_MAP_ERROR_KM: f64 = 0.01;

/// The fields of one watch and how aircraft are assigned and compared.
#[derive(Clone, Debug)]
pub struct Region {
    fields: Vec<Field>,
    router: Router,
    /// The frame outputs and the conflict probe use: the one field's own, or the region's.
    scene: Scene,
    proj: Projection,
    /// Per field, its map into `proj` (`None` for the single-scene watch).
    maps: Option<Vec<FieldMap>>,
}

impl Region {
    /// One field in its own frame: the single-scene watch.
    pub fn single(scene: &Scene, radius_km: f64) -> Result<Region> {
        let field = Field {
            name: scene.name.clone(),
            scene: scene.clone(),
            radius_km,
            model: 0,
            source: "--scene".into(),
        };
        Region::build(vec![field], DEFAULT_HYSTERESIS_KM, None)
    }

    /// A region of `fields` (1 to [`MAX_FIELDS`], names unique) in a frame centred on them.
    pub fn new(fields: Vec<Field>, hysteresis_km: f64) -> Result<Region> {
        let origins: Vec<[f64; 2]> = fields
            .iter()
            .map(|f| [f.scene.origin_lat_deg, f.scene.origin_lon_deg])
            .collect();
        let frame = frame::region_scene("region", &origins);
        Region::build(fields, hysteresis_km, Some(frame))
    }

    /// A region of `fields` in the frame `frame` (another region's: its fields changed).
    pub fn within(fields: Vec<Field>, hysteresis_km: f64, frame: &Scene) -> Result<Region> {
        Region::build(fields, hysteresis_km, Some(frame.clone()))
    }

    fn build(fields: Vec<Field>, hysteresis_km: f64, frame: Option<Scene>) -> Result<Region> {
        if fields.is_empty() || fields.len() > MAX_FIELDS {
            return Err(Error::Config(format!(
                "{} fields: a watch serves 1 to {MAX_FIELDS} (docs/LIMITS.md)",
                fields.len()
            )));
        }
        let mut names = std::collections::BTreeMap::new();
        for f in &fields {
            f.validate()?;
            if let Some(other) = names.insert(f.name.as_str(), f.source.as_str()) {
                return Err(Error::Config(format!(
                    "two fields are named `{}` ({other} and {}): names must be unique",
                    f.name, f.source
                )));
            }
        }
        let origins: Vec<[f64; 2]> = fields
            .iter()
            .map(|f| [f.scene.origin_lat_deg, f.scene.origin_lon_deg])
            .collect();
        let places: Vec<Place> = fields
            .iter()
            .map(|f| Place {
                proj: Projection::new(&f.scene),
                radius_km: f.radius_km,
            })
            .collect();
        let (scene, maps) = match frame {
            None => (fields[0].scene.clone(), None),
            Some(scene) => {
                let region = Projection::new(&scene);
                let mut maps = Vec::with_capacity(fields.len());
                for (f, p) in fields.iter().zip(&places) {
                    let far = region.distance_km(f.scene.origin_lat_deg, f.scene.origin_lon_deg);
                    let map = FieldMap::fit(&p.proj, &region, p.radius_km)?;
                    if far > MAX_SPAN_KM || map.max_error_km > MAX_MAP_ERROR_KM {
                        return Err(Error::Config(format!(
                            "{}: the field is {far:.0} km from the region's centre ({:.4}, {:.4}); one watch covers at most {MAX_SPAN_KM} km around it (docs/SCALE.md: run a watch per region)",
                            f.source, scene.origin_lat_deg, scene.origin_lon_deg
                        )));
                    }
                    maps.push(map);
                }
                (scene, Some(maps))
            }
        };
        let router = Router::new(places, &origins, hysteresis_km)?;
        Ok(Region {
            proj: Projection::new(&scene),
            fields,
            router,
            scene,
            maps,
        })
    }

    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    pub fn router(&self) -> &Router {
        &self.router
    }

    /// Whether this is a region's watch (outputs then name each aircraft's field and are in
    /// the region frame).
    pub fn is_region(&self) -> bool {
        self.maps.is_some()
    }

    /// The frame of every output and of the conflict probe.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn proj(&self) -> &Projection {
        &self.proj
    }

    /// Field `i`'s map into the region frame (`None`: the single-scene watch).
    pub fn map(&self, i: u32) -> Option<&FieldMap> {
        self.maps.as_ref().map(|m| &m[i as usize])
    }

    /// The largest error of any field's map, km (0 for the single-scene watch).
    pub fn max_map_error_km(&self) -> f64 {
        self.maps
            .iter()
            .flatten()
            .map(|m| m.max_error_km)
            .fold(0.0, f64::max)
    }

    /// The radius of a disk around the region frame's origin that holds every field's disk, km
    /// (what a map of the region shows).
    pub fn extent_km(&self) -> f64 {
        self.fields
            .iter()
            .map(|f| {
                self.proj
                    .distance_km(f.scene.origin_lat_deg, f.scene.origin_lon_deg)
                    + f.radius_km
            })
            .fold(0.0, f64::max)
    }

    /// The index of the field named `name`.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        self.fields
            .iter()
            .position(|f| f.name == name)
            .map(|i| i as u32)
    }
}
