//! Plane geometry for the arena: segments, circles, ray casts, contact.

/// A point or vector in metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct V2 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
}

impl V2 {
    /// A vector.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// Unit vector at angle `a` (rad).
    pub fn angle(a: f64) -> Self {
        let (s, c) = a.sin_cos();
        Self { x: c, y: s }
    }
    fn sub(self, o: V2) -> V2 {
        V2::new(self.x - o.x, self.y - o.y)
    }
    fn dot(self, o: V2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    fn cross(self, o: V2) -> f64 {
        self.x * o.y - self.y * o.x
    }
}

/// A wall or polygon edge.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    /// One end.
    pub a: V2,
    /// The other end.
    pub b: V2,
}

/// A round obstacle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Circle {
    /// Centre.
    pub c: V2,
    /// Radius, m.
    pub r: f64,
}

impl Segment {
    /// Distance along the ray (origin `o`, unit direction `d`) to this segment, if hit.
    pub fn ray(&self, o: V2, d: V2) -> Option<f64> {
        let e = self.b.sub(self.a);
        let denom = d.cross(e);
        if denom.abs() < 1e-15 {
            return None;
        }
        let w = self.a.sub(o);
        let t = w.cross(e) / denom;
        let u = w.cross(d) / denom;
        (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
    }

    /// Distance from point p to this segment.
    pub fn distance(&self, p: V2) -> f64 {
        let e = self.b.sub(self.a);
        let l2 = e.dot(e);
        let t = if l2 > 0.0 {
            (p.sub(self.a).dot(e) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = V2::new(self.a.x + t * e.x, self.a.y + t * e.y);
        let v = p.sub(q);
        v.dot(v).sqrt()
    }
}

impl Segment {
    /// Do the two segments cross or touch?
    pub fn intersects(&self, o: &Segment) -> bool {
        let (e, f) = (self.b.sub(self.a), o.b.sub(o.a));
        let side = |e: V2, a: V2, p: V2| e.cross(p.sub(a));
        let (d1, d2) = (side(e, self.a, o.a), side(e, self.a, o.b));
        let (d3, d4) = (side(f, o.a, self.a), side(f, o.a, self.b));
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        // Collinear or touching at an end: a zero-width overlap counts.
        let on = |s: &Segment, p: V2| s.distance(p) < 1e-12;
        on(self, o.a) || on(self, o.b) || on(o, self.a) || on(o, self.b)
    }
}

/// Is `p` inside (or on) the convex, counter-clockwise polygon `poly`?
pub fn convex_contains(poly: &[V2], p: V2) -> bool {
    let n = poly.len();
    n >= 3
        && (0..n).all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            b.sub(a).cross(p.sub(a)) >= 0.0
        })
}

impl Circle {
    /// Distance along the ray to this circle's boundary, if hit from outside.
    pub fn ray(&self, o: V2, d: V2) -> Option<f64> {
        let m = o.sub(self.c);
        let b = m.dot(d);
        let c = m.dot(m) - self.r * self.r;
        if c > 0.0 && b > 0.0 {
            return None;
        }
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        Some((-b - disc.sqrt()).max(0.0))
    }

    /// Distance from point p to the circle's boundary (negative inside).
    pub fn distance(&self, p: V2) -> f64 {
        let v = p.sub(self.c);
        v.dot(v).sqrt() - self.r
    }
}
