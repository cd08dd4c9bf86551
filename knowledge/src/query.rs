//! SPARQL query files: parsed once (a syntax error names file, line and
//! column), run with `?target` bound, rows converted to plain values.

use crate::error::{KnowledgeError, Location};
use crate::local_name;
use crate::store::Knowledge;
use oxigraph::model::{NamedNode, Term, Variable};
use oxigraph::sparql::{PreparedSparqlQuery, QueryResults, SparqlEvaluator, SparqlSyntaxError};
use std::path::{Path, PathBuf};

/// A value of a result row: IRIs in the geosem namespace become their local
/// name (`Cup`), numbers stay numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Value {
    Name(String),
    Number(f64),
    Text(String),
    Unbound,
}

impl Value {
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Name(s) | Value::Text(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Number(n) => Some(*n),
            Value::Text(s) => s.parse().ok(),
            _ => None,
        }
    }
}

pub type Row = Vec<Value>;

/// A parsed query file.
#[derive(Clone)]
pub struct QueryFile {
    pub name: String,
    pub path: PathBuf,
    pub text: String,
    /// The projected variables, in order: the columns of every row.
    pub variables: Vec<String>,
    parsed: spargebra::Query,
    prepared: PreparedSparqlQuery,
}

impl std::fmt::Debug for QueryFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QueryFile")
            .field("name", &self.name)
            .field("path", &self.path)
            .field("variables", &self.variables)
            .finish()
    }
}

/// A located error from oxigraph's syntax error, whose message starts
/// "error at L:C: ..." (the error offers no position otherwise).
pub(crate) fn syntax_error(path: &Path, source: SparqlSyntaxError) -> KnowledgeError {
    let mut location = Location::file(path);
    let message = source.to_string();
    if let Some(rest) = message.strip_prefix("error at ") {
        if let Some((pos, _)) = rest
            .split_once(':')
            .and_then(|(l, r)| r.split_once(':').map(|(c, _)| ((l, c), ())))
        {
            if let (Ok(l), Ok(c)) = (pos.0.trim().parse(), pos.1.trim().parse()) {
                location = Location::at(path, l, c);
            }
        }
    }
    KnowledgeError::Sparql { location, source }
}

impl QueryFile {
    /// Parse a SELECT query. `name` is what the engine matches on (the file stem).
    pub fn parse(path: &Path, text: &str) -> Result<QueryFile, KnowledgeError> {
        let parsed = spargebra::SparqlParser::new()
            .parse_query(text)
            .map_err(|e| syntax_error(path, e))?;
        let variables = projected_variables(&parsed).ok_or_else(|| KnowledgeError::Query {
            location: Location::file(path),
            message: "only `SELECT ?a ?b ...` queries with explicit variables can feed the rules"
                .into(),
        })?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prepared = SparqlEvaluator::new().for_query(parsed.clone());
        Ok(QueryFile {
            name,
            path: path.to_path_buf(),
            text: text.to_string(),
            variables,
            parsed,
            prepared,
        })
    }

    pub fn load(path: &Path) -> Result<QueryFile, KnowledgeError> {
        let text = std::fs::read_to_string(path).map_err(|source| KnowledgeError::Io {
            location: Location::file(path),
            source,
        })?;
        QueryFile::parse(path, &text)
    }

    /// Run on the store with the given variables bound to geosem-namespace IRIs.
    pub fn run(
        &self,
        knowledge: &Knowledge,
        bind: &[(&str, &str)],
    ) -> Result<Vec<Row>, KnowledgeError> {
        if let Some(endpoint) = knowledge.endpoint() {
            let text = self.remote_text(bind)?;
            return knowledge
                .read_remote(endpoint, &text, &self.variables)
                .map_err(|e| match e {
                    // Still "unreachable": a run with a journal runs degraded.
                    KnowledgeError::Unreachable { url, message } => KnowledgeError::Unreachable {
                        url,
                        message: format!("{}: {message}", self.path.display()),
                    },
                    e => KnowledgeError::RemoteQuery {
                        location: Location::file(&self.path),
                        source: Box::new(e),
                    },
                });
        }
        // oxigraph substitutes only projected variables; `?target` is used
        // inside the pattern, so bind it with a VALUES block in the algebra.
        let prepared = if bind.is_empty() {
            self.prepared.clone()
        } else {
            SparqlEvaluator::new().for_query(self.bound(bind)?)
        };
        let eval_err = |source| KnowledgeError::Evaluation {
            location: Location::file(&self.path),
            source,
        };
        let results = prepared
            .on_store(&knowledge.store())
            .execute()
            .map_err(eval_err)?;
        let QueryResults::Solutions(solutions) = results else {
            return Err(KnowledgeError::Query {
                location: Location::file(&self.path),
                message: "expected a SELECT query".into(),
            });
        };
        let mut rows = Vec::new();
        for s in solutions {
            let s = s.map_err(eval_err)?;
            let row = self
                .variables
                .iter()
                .map(|v| match s.get(v.as_str()) {
                    None => Value::Unbound,
                    Some(t) => to_value(t),
                })
                .collect();
            rows.push(row);
        }
        Ok(rows)
    }

    /// The query with the given variables bound (a `VALUES` block joined
    /// under the projection, as [`QueryFile::run`] evaluates it).
    pub fn bound(&self, bind: &[(&str, &str)]) -> Result<spargebra::Query, KnowledgeError> {
        if bind.is_empty() {
            return Ok(self.parsed.clone());
        }
        let mut vars = Vec::new();
        let mut row = Vec::new();
        for (var, local) in bind {
            let iri = NamedNode::new(crate::gs(local)).map_err(|e| KnowledgeError::Query {
                location: Location::file(&self.path),
                message: format!("cannot bind ?{var} to {local:?}: {e}"),
            })?;
            let v = Variable::new(*var).map_err(|e| KnowledgeError::Query {
                location: Location::file(&self.path),
                message: e.to_string(),
            })?;
            vars.push(v);
            row.push(Some(spargebra::term::GroundTerm::NamedNode(iri)));
        }
        Ok(bind_values(&self.parsed, vars, row))
    }

    /// The text sent to an endpoint: the file with each bound variable that
    /// is not projected replaced by its IRI (Virtuoso 7.2 cannot start a
    /// property path such as `?target rdfs:subClassOf* ?t` at a variable a
    /// `VALUES` block binds: "transitive start not given"); the bound algebra
    /// ([`QueryFile::bound`]) when a bound variable is projected. The shipped
    /// queries use `?target` at their top level only, where both mean the
    /// same.
    pub fn remote_text(&self, bind: &[(&str, &str)]) -> Result<String, KnowledgeError> {
        if bind
            .iter()
            .any(|(v, _)| self.variables.iter().any(|p| p == v))
        {
            return Ok(self.bound(bind)?.to_string());
        }
        let mut text = self.text.clone();
        for (var, local) in bind {
            crate::relation::check_class_name(local)?;
            text = substitute_variable(&text, var, &format!("<{}>", crate::gs(local)));
        }
        Ok(text)
    }
}

/// `text` with every `?var` and `$var` (not a longer name, not in a
/// comment or a string) replaced by `term`.
fn substitute_variable(text: &str, var: &str, term: &str) -> String {
    let is_name = |c: char| c.is_alphanumeric() || c == '_' || c == '\u{B7}';
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let mut quote: Option<char> = None;
        let mut rest = line;
        while let Some(c) = rest.chars().next() {
            if let Some(q) = quote {
                let n = if c == '\\' {
                    rest.chars().take(2).map(char::len_utf8).sum()
                } else {
                    c.len_utf8()
                };
                out.push_str(&rest[..n]);
                rest = &rest[n..];
                if c == q {
                    quote = None;
                }
                continue;
            }
            match c {
                '#' => {
                    out.push_str(rest);
                    rest = "";
                }
                '"' | '\'' => {
                    quote = Some(c);
                    out.push(c);
                    rest = &rest[1..];
                }
                '?' | '$'
                    if rest[1..].starts_with(var)
                        && !rest[1 + var.len()..].starts_with(is_name) =>
                {
                    out.push_str(term);
                    rest = &rest[1 + var.len()..];
                }
                // An IRI may hold `#` and `?`: copy it whole.
                '<' if rest
                    .find('>')
                    .is_some_and(|e| !rest[..e].contains(char::is_whitespace)) =>
                {
                    let e = rest.find('>').unwrap_or(0) + 1;
                    out.push_str(&rest[..e]);
                    rest = &rest[e..];
                }
                _ => {
                    out.push(c);
                    rest = &rest[c.len_utf8()..];
                }
            }
        }
    }
    out
}

fn to_value(t: &Term) -> Value {
    match t {
        Term::NamedNode(n) => Value::Name(local_name(n.as_str()).to_string()),
        Term::BlankNode(b) => Value::Text(format!("_:{}", b.as_str())),
        Term::Literal(l) => match l.value().parse::<f64>() {
            Ok(n) if is_numeric(l.datatype().as_str()) => Value::Number(n),
            _ => Value::Text(l.value().to_string()),
        },
        #[allow(unreachable_patterns)]
        _ => Value::Text(t.to_string()),
    }
}

fn is_numeric(dt: &str) -> bool {
    dt.strip_prefix("http://www.w3.org/2001/XMLSchema#")
        .is_some_and(|l| {
            matches!(
                l,
                "double" | "float" | "decimal" | "integer" | "int" | "long" | "nonNegativeInteger"
            )
        })
}

/// The query with `VALUES (vars) { (row) }` joined under its projection.
fn bind_values(
    query: &spargebra::Query,
    variables: Vec<Variable>,
    row: Vec<Option<spargebra::term::GroundTerm>>,
) -> spargebra::Query {
    use spargebra::algebra::GraphPattern;
    fn inject(p: &GraphPattern, values: &GraphPattern) -> GraphPattern {
        match p {
            GraphPattern::Project { inner, variables } => GraphPattern::Project {
                inner: Box::new(inject(inner, values)),
                variables: variables.clone(),
            },
            GraphPattern::Distinct { inner } => GraphPattern::Distinct {
                inner: Box::new(inject(inner, values)),
            },
            GraphPattern::Reduced { inner } => GraphPattern::Reduced {
                inner: Box::new(inject(inner, values)),
            },
            GraphPattern::Slice {
                inner,
                start,
                length,
            } => GraphPattern::Slice {
                inner: Box::new(inject(inner, values)),
                start: *start,
                length: *length,
            },
            GraphPattern::OrderBy { inner, expression } => GraphPattern::OrderBy {
                inner: Box::new(inject(inner, values)),
                expression: expression.clone(),
            },
            // Below grouping and its BINDs, where ?target is in scope.
            GraphPattern::Group {
                inner,
                variables,
                aggregates,
            } => GraphPattern::Group {
                inner: Box::new(inject(inner, values)),
                variables: variables.clone(),
                aggregates: aggregates.clone(),
            },
            GraphPattern::Extend {
                inner,
                variable,
                expression,
            } => GraphPattern::Extend {
                inner: Box::new(inject(inner, values)),
                variable: variable.clone(),
                expression: expression.clone(),
            },
            GraphPattern::Filter { expr, inner } => GraphPattern::Filter {
                expr: expr.clone(),
                inner: Box::new(inject(inner, values)),
            },
            other => GraphPattern::Join {
                left: Box::new(values.clone()),
                right: Box::new(other.clone()),
            },
        }
    }
    let values = GraphPattern::Values {
        variables,
        bindings: vec![row],
    };
    match query {
        spargebra::Query::Select {
            dataset,
            pattern,
            base_iri,
        } => spargebra::Query::Select {
            dataset: dataset.clone(),
            pattern: inject(pattern, &values),
            base_iri: base_iri.clone(),
        },
        other => other.clone(),
    }
}

/// The projected variables of a SELECT, in order, from the parsed algebra.
fn projected_variables(query: &spargebra::Query) -> Option<Vec<String>> {
    use spargebra::algebra::GraphPattern;
    let spargebra::Query::Select { pattern, .. } = query else {
        return None;
    };
    let mut p = pattern;
    loop {
        match p {
            GraphPattern::Project { variables, .. } => {
                return Some(variables.iter().map(|v| v.as_str().to_string()).collect())
            }
            GraphPattern::Distinct { inner }
            | GraphPattern::Reduced { inner }
            | GraphPattern::Slice { inner, .. }
            | GraphPattern::OrderBy { inner, .. } => p = inner,
            _ => return None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::substitute_variable;

    #[test]
    fn a_bound_variable_is_replaced_outside_comments_strings_iris_and_longer_names() {
        let q = "# ?target here stays\nSELECT ?x WHERE { ?target <http://a/b#?target> ?x . ?targets ?p $target FILTER(?x != \"?target\") }";
        assert_eq!(
            substitute_variable(q, "target", "<T>"),
            "# ?target here stays\nSELECT ?x WHERE { <T> <http://a/b#?target> ?x . ?targets ?p <T> FILTER(?x != \"?target\") }"
        );
    }
}
