//! Operator overloading: `x * y.sin() + 2`, with integers and floats on either side.

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::number::Number;
use crate::store::Expr;

impl Add for Expr {
    type Output = Expr;
    fn add(self, rhs: Expr) -> Expr {
        Expr::add_all([self, rhs])
    }
}

impl Sub for Expr {
    type Output = Expr;
    fn sub(self, rhs: Expr) -> Expr {
        Expr::linear_combination([(Number::ONE, self), (Number::MINUS_ONE, rhs)])
    }
}

impl Mul for Expr {
    type Output = Expr;
    fn mul(self, rhs: Expr) -> Expr {
        Expr::mul_all([self, rhs])
    }
}

impl Div for Expr {
    type Output = Expr;
    fn div(self, rhs: Expr) -> Expr {
        self * rhs.powi(-1)
    }
}

impl Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.scale(&Number::MINUS_ONE)
    }
}

macro_rules! scalar_ops {
    ($t:ty, $conv:expr) => {
        impl From<$t> for Expr {
            fn from(v: $t) -> Expr {
                $conv(v)
            }
        }
        impl Add<$t> for Expr {
            type Output = Expr;
            fn add(self, rhs: $t) -> Expr {
                self + Expr::from(rhs)
            }
        }
        impl Add<Expr> for $t {
            type Output = Expr;
            fn add(self, rhs: Expr) -> Expr {
                Expr::from(self) + rhs
            }
        }
        impl Sub<$t> for Expr {
            type Output = Expr;
            fn sub(self, rhs: $t) -> Expr {
                self - Expr::from(rhs)
            }
        }
        impl Sub<Expr> for $t {
            type Output = Expr;
            fn sub(self, rhs: Expr) -> Expr {
                Expr::from(self) - rhs
            }
        }
        impl Mul<$t> for Expr {
            type Output = Expr;
            fn mul(self, rhs: $t) -> Expr {
                self * Expr::from(rhs)
            }
        }
        impl Mul<Expr> for $t {
            type Output = Expr;
            fn mul(self, rhs: Expr) -> Expr {
                Expr::from(self) * rhs
            }
        }
        impl Div<$t> for Expr {
            type Output = Expr;
            fn div(self, rhs: $t) -> Expr {
                self / Expr::from(rhs)
            }
        }
        impl Div<Expr> for $t {
            type Output = Expr;
            fn div(self, rhs: Expr) -> Expr {
                Expr::from(self) / rhs
            }
        }
    };
}

scalar_ops!(i64, Expr::int);
scalar_ops!(f64, Expr::float);

impl std::iter::Sum for Expr {
    fn sum<I: Iterator<Item = Expr>>(iter: I) -> Expr {
        Expr::add_all(iter)
    }
}

impl std::iter::Product for Expr {
    fn product<I: Iterator<Item = Expr>>(iter: I) -> Expr {
        Expr::mul_all(iter)
    }
}

impl From<Number> for Expr {
    fn from(n: Number) -> Expr {
        Expr::num(n)
    }
}
